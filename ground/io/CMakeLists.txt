# Files in and out: bounded reading of input files, strict numeric CSV reading,
# whole CSV records (apply), turntable rows as CSV text, atomic file
# replacement, SVG plots, SHA-256 (OpenSSL's libcrypto), the names of the
# per-star status bits.
# Depends on nothing else in ground/.
starcal_ground_library(io
  SOURCES
    atomic_file.cpp
    csv.cpp
    column_names.cpp
    csv_records.cpp
    sha256.cpp
    status_names.cpp
    input_error.cpp
    input_file.cpp
    svg_plot.cpp
    turntable_rows.cpp
  DEPS starcal::common)
# Private: no ground header includes OpenSSL's.
target_link_libraries(starcal_ground_io PRIVATE OpenSSL::Crypto)
