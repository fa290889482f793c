#include "gp_query.hpp"

namespace annulus::rom::detail {
#define ANNULUS_GP_QUERY_NAME gpQueryPortable
#include "gp_query.inc"
#undef ANNULUS_GP_QUERY_NAME
}  // namespace annulus::rom::detail
