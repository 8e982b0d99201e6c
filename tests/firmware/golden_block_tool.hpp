// The frame of make-golden.sh's block helpers (golden_scurve.cpp,
// golden_thermal.cpp): read a packed table, append one optional block
// through the common encoder, write the result.
//   usage: PROGRAM IN.bin OUT.bin
// `append(bytes, size, capacity)` appends the block to bytes[0, size)
// (the table as read, with room up to capacity) and returns the encoder's
// verdict; the table's own header is there to read (detector size ...).
#pragma once

#include <cstdio>
#include <vector>

#include "starcal/common/table_encoder.hpp"
#include "starcal/common/table_layout.hpp"

template <typename Append>
int append_block_to_table_file(int argc, char** argv, Append&& append) {
  namespace sc = starcal::common;
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s IN.bin OUT.bin\n", argv[0]);
    return 2;
  }
  std::FILE* in = std::fopen(argv[1], "rb");
  if (in == nullptr) {
    std::fprintf(stderr, "%s: cannot open\n", argv[1]);
    return 1;
  }
  std::vector<std::uint8_t> bytes;
  for (int c = std::fgetc(in); c != EOF; c = std::fgetc(in)) bytes.push_back(static_cast<std::uint8_t>(c));
  std::fclose(in);
  if (bytes.size() < sc::kHeaderSize + sc::kCrcSize) {
    std::fprintf(stderr, "%s: not a table\n", argv[1]);
    return 1;
  }
  std::size_t size = bytes.size();
  bytes.resize(size + 4096u);
  const sc::EncodeError e = append(bytes.data(), size, bytes.size());
  if (e != sc::EncodeError::kNone) {
    std::fprintf(stderr, "%s: %s\n", argv[1], sc::encode_error_name(e));
    return 1;
  }
  bytes.resize(size);
  std::FILE* out = std::fopen(argv[2], "wb");
  if (out == nullptr || std::fwrite(bytes.data(), 1, bytes.size(), out) != bytes.size() || std::fclose(out) != 0) {
    std::fprintf(stderr, "%s: cannot write\n", argv[2]);
    return 1;
  }
  return 0;
}
