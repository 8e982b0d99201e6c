/* The record type of the generated golden headers stars_*.h (hand-written,
   not generated). One query centroid and what the flight runtime on the host
   (x86-64, `starcal apply`) returned for it with the table of that header's
   kind K: in the runtime of scalar K, and in double (the reference for the
   float/fixed error bounds, on the same table). */
#pragma once

typedef struct {
  double x_px, y_px;   /* query centroid, as written in the query CSV */
  double cx_px, cy_px; /* x_px, y_px columns of `apply --scalar K` */
  double vx, vy, vz;   /* unit star vector of `apply --scalar K` (the paper's eq. 10) */
  unsigned status;     /* StarStatus bits (common/status.hpp) of `apply --scalar K` */
  double rvx, rvy, rvz; /* unit star vector of `apply --scalar f64`, same table */
} starcal_golden_star;
