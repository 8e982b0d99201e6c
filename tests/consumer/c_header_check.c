/* starcal.h on its own, for the ctests c_api.header_unpadded_*: compiled
 * with -Wpadded -Werror, so that a public struct with hidden padding (whose
 * bytes a telemetry copy would carry unset) fails. */
#include "starcal/flight/starcal.h"

int starcal_header_check_sizes(void) {
  return (int)(sizeof(starcal_star_f64) + sizeof(starcal_star_f32) + sizeof(starcal_star_fixed) +
               sizeof(starcal_table_info));
}
