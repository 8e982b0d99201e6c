// Writes the seed corpus of fuzz_table and fuzz_table_diff (tests/corpus/table/)
// from the flight tests' table builder: valid tables of each stored kind and a
// few shapes, version 1 (no block) and version 2 (an S-curve block, a
// temperature block, both, an unknown optional block, an unknown
// must-understand block, a recalibration block, a star-weight block), each prefixed by the fuzz input's mode byte
// (1 = re-seal the CRC).
//   c++ -std=c++17 -Icommon/include -Iflight/include -Itests tests/fuzz/make_table_seeds.cpp -o /tmp/seeds
//   /tmp/seeds tests/corpus/table
#include <cstdio>
#include <string>
#include <vector>

#include "starcal/common/table_recalibration_block.hpp"
#include "starcal/common/table_sigma_encoder.hpp"
#include "support/synthetic_table.hpp"

namespace {

namespace sc = starcal::common;
namespace st = starcal::testing;
using Bytes = std::vector<std::uint8_t>;

/// t with one more block (tag, flags, payload; by default 4 bytes) before
/// its CRC: a version-2 table, resealed.
Bytes with_block(Bytes t, std::uint16_t tag, std::uint16_t flags, Bytes payload = {0xED, 0x5E, 0, 0}) {
  Bytes b(8u, 0u);
  sc::put_u16(b.data(), tag);
  sc::put_u16(b.data() + 2, flags);
  sc::put_u32(b.data() + 4, static_cast<std::uint32_t>(payload.size()));
  b.insert(b.end(), payload.begin(), payload.end());
  t.insert(t.end() - 4, b.begin(), b.end());
  sc::put_u16(t.data() + sc::hdr::kVersion, sc::kFormatVersionBlocks);
  sc::put_u32(t.data() + sc::hdr::kTotalSize, static_cast<std::uint32_t>(t.size()));
  st::reseal(t);
  return t;
}

bool write_seed(const std::string& path, unsigned char mode, const Bytes& t) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return false;
  std::fputc(mode, f);
  std::fwrite(t.data(), 1, t.size(), f);
  return std::fclose(f) == 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  using sc::ScalarKind;
  const char* names[] = {"", "f64", "f32", "fixed"};
  struct Shape { unsigned nx, ny; int flag; const char* tag; };
  const Shape shapes[] = {{5, 5, -1, "5x5"}, {2, 2, -1, "2x2"}, {10, 7, 3, "10x7_flagged"}};
  constexpr std::uint16_t kUnknownTag = 0x7F01u;
  for (ScalarKind kind : {ScalarKind::kF64, ScalarKind::kF32, ScalarKind::kFixed}) {
    std::vector<std::pair<std::string, Bytes>> seeds;
    for (const Shape& sh : shapes) {
      st::RegularMesh s;
      s.nx = static_cast<std::uint16_t>(sh.nx);
      s.ny = static_cast<std::uint16_t>(sh.ny);
      s.flagged_cell = sh.flag;
      seeds.emplace_back(sh.tag, st::pack(st::regular_model(s), kind));
    }
    st::RegularMesh s;
    const st::SyntheticModel plain = st::regular_model(s);
    st::SyntheticModel scurve = plain, thermal = plain, both = plain;
    scurve.has_scurve = both.has_scurve = true;
    scurve.scurve = both.scurve = st::sawtooth_scurve(12, 0.042, 0.036, plain.centre_x, plain.centre_y, 724.0);
    thermal.has_thermal = both.has_thermal = true;
    thermal.thermal = both.thermal = st::paper_thermal(plain);
    seeds.emplace_back("v2_scurve", st::pack(scurve, kind));
    seeds.emplace_back("v2_thermal", st::pack(thermal, kind));
    seeds.emplace_back("v2_scurve_thermal", st::pack(both, kind));
    seeds.emplace_back("v2_unknown_optional", with_block(st::pack(thermal, kind), kUnknownTag, 0u));
    seeds.emplace_back("v2_unknown_must_understand", with_block(st::pack(scurve, kind), kUnknownTag, 1u));
    // A recalibrated table: the change of optics recorded after a base table's CRC.
    Bytes recal(sc::recal_blk::kLength, 0u);
    sc::put_u32(recal.data() + sc::recal_blk::kBaseCrc, 0x1234ABCDu);
    sc::put_u32(recal.data() + sc::recal_blk::kBaseSize, 4096u);
    recal[sc::recal_blk::kStart] = sc::kRecalStartTable;
    sc::put_f64(recal.data() + sc::recal_blk::kDeltaF, 0.72);
    sc::put_f64(recal.data() + sc::recal_blk::kDeltaX0, 0.3);
    sc::put_f64(recal.data() + sc::recal_blk::kDeltaY0, -0.2);
    sc::put_f64(recal.data() + sc::recal_blk::kRadial, 0.05);
    seeds.emplace_back("v2_recalibration",
                       with_block(st::pack(both, kind), static_cast<std::uint16_t>(sc::BlockTag::kRecalibration), 0u, recal));
    // Star weights: every cell's σ, after the S-curve and thermal blocks.
    {
      Bytes w = st::pack(both, kind);
      const std::size_t cells = static_cast<std::size_t>(plain.nx - 1) * static_cast<std::size_t>(plain.ny - 1);
      std::vector<double> sx(cells), sy(cells);
      for (std::size_t c = 0; c < cells; ++c) {
        sx[c] = 1.0 + 0.05 * static_cast<double>(c);
        sy[c] = 1.5 + 0.03 * static_cast<double>(c);
      }
      std::size_t size = w.size();
      w.resize(size + sc::sigma_block_size(cells));
      if (sc::append_sigma_block(w.data(), size, w.size(), sx.data(), sy.data()) != sc::EncodeError::kNone) return 1;
      w.resize(size);
      seeds.emplace_back("v2_star_sigma", w);
    }
    for (const auto& [tag, t] : seeds) {
      if (t.empty()) return 1;
      for (unsigned char mode : {static_cast<unsigned char>(0), static_cast<unsigned char>(1)}) {
        const std::string path =
            std::string(argv[1]) + "/" + names[static_cast<int>(kind)] + "_" + tag + (mode ? "_reseal" : "") + ".bin";
        if (!write_seed(path, mode, t)) return 1;
      }
    }
  }
  return 0;
}
