// Everything of the flight runtime in one include.
#pragma once

#include "starcal/common/status.hpp"
#include "starcal/common/table_layout.hpp"
#include "starcal/flight/cell_lookup.hpp"
#include "starcal/flight/coefficient_table.hpp"
#include "starcal/flight/config.hpp"
#include "starcal/flight/corrector.hpp"
#include "starcal/flight/fixed.hpp"
#include "starcal/flight/frame_corrector.hpp"
#include "starcal/flight/lookup_grid_builder.hpp"
#include "starcal/flight/star_frame.hpp"
#include "starcal/flight/star_vector.hpp"
#include "starcal/flight/table_decoder.hpp"
#include "starcal/flight/table_store.hpp"
#include "starcal/flight/weighted_corrector.hpp"
#include "starcal/flight/frame_optics.hpp"
