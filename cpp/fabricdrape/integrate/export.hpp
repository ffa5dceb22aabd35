// Symbol visibility of libfabricdrape_cvode. The library is built with hidden visibility
// so that the SUNDIALS archives it links stay private (Debian's libSimTKmath exports an older
// CPodes under the same names; docs/stack.md). Only what is marked here is exported.
#pragma once

#if defined(FABRICDRAPE_BUILDING_CVODE)
#define FABRICDRAPE_CVODE_API __attribute__((visibility("default")))
#else
#define FABRICDRAPE_CVODE_API
#endif
