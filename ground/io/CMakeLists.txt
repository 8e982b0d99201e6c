# Files in and out: strict numeric CSV reading, turntable rows as CSV text,
# atomic file replacement, SVG plots. Depends on nothing else in ground/.
starcal_ground_library(io
  SOURCES
    atomic_file.cpp
    csv.cpp
    svg_plot.cpp
    turntable_rows.cpp)
