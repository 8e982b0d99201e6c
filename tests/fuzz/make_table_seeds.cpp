// Writes the seed corpus of fuzz_table (tests/corpus/table/) from the flight
// tests' table builder: valid tables of each stored kind and a few shapes,
// each prefixed by the fuzz input's mode byte (1 = re-seal the CRC).
//   c++ -std=c++17 -Icommon/include -Iflight/include -Itests tests/fuzz/make_table_seeds.cpp -o /tmp/seeds
//   /tmp/seeds tests/corpus/table
#include <cstdio>
#include <string>

#include "support/synthetic_table.hpp"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  using starcal::common::ScalarKind;
  const char* names[] = {"", "f64", "f32", "fixed"};
  struct Shape { unsigned nx, ny; int flag; const char* tag; };
  const Shape shapes[] = {{5, 5, -1, "5x5"}, {2, 2, -1, "2x2"}, {10, 7, 3, "10x7_flagged"}};
  for (ScalarKind kind : {ScalarKind::kF64, ScalarKind::kF32, ScalarKind::kFixed}) {
    for (const Shape& sh : shapes) {
      starcal::testing::RegularMesh s;
      s.nx = static_cast<std::uint16_t>(sh.nx);
      s.ny = static_cast<std::uint16_t>(sh.ny);
      s.flagged_cell = sh.flag;
      const auto t = starcal::testing::pack(starcal::testing::regular_model(s), kind);
      for (unsigned char mode : {0, 1}) {
        const std::string path = std::string(argv[1]) + "/" + names[static_cast<int>(kind)] + "_" + sh.tag +
                                 (mode ? "_reseal" : "") + ".bin";
        std::FILE* f = std::fopen(path.c_str(), "wb");
        if (!f) return 1;
        std::fputc(mode, f);
        std::fwrite(t.data(), 1, t.size(), f);
        std::fclose(f);
      }
    }
  }
  return 0;
}
