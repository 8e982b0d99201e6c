// starcal apply --table T.bin IN.csv --out OUT.csv [--scalar f64|f32|fixed]
// Corrects every centroid of IN.csv THROUGH THE FLIGHT RUNTIME (TableStore +
// correct_star in the chosen scalar; default: the table's stored kind) and
// writes x_px,y_px,vx,vy,vz,status, one row per input row, same order.
// x_px, y_px echo the input centroid; status is the StarStatus bit set of
// common/status.hpp (0 ok, 1 extrapolated, 2 flagged cell, 4 off detector,
// 8 non-finite input, 16 no table).
#include <charconv>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "command.hpp"
#include "starcal/common/table_header.hpp"
#include "starcal/flight/fixed_convert.hpp"
#include "starcal/flight/runtime.hpp"
#include "starcal/ground/io/atomic_file.hpp"
#include "starcal/ground/io/csv.hpp"
#include "starcal/ground/table/table_report.hpp"

namespace {

using starcal::common::TableStatus;
constexpr std::size_t kCap = starcal::common::kMaxMeshDim;

template <typename T>
void append_number(std::string& out, T v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

template <typename Scalar>
std::string run(const std::vector<std::uint8_t>& bytes, const std::string& table_path,
                const starcal::ground::CsvColumns& csv) {
  namespace sf = starcal::flight;
  auto store = std::make_unique<sf::TableStore<Scalar, kCap, kCap>>();
  const TableStatus st = store->load_and_activate(bytes.data(), bytes.size());
  if (st != TableStatus::kOk) {
    throw std::runtime_error(table_path + ":0: the flight runtime refuses the table: " +
                             starcal::common::table_status_name(st));
  }
  auto reader = store->acquire();
  const auto& t = *reader.table();
  std::string out = "x_px,y_px,vx,vy,vz,status\n";
  out.reserve(64 * csv.rows() + 32);
  for (std::size_t r = 0; r < csv.rows(); ++r) {
    const double x = csv.columns[0][r];
    const double y = csv.columns[1][r];
    double v[3];
    unsigned status = 0;
    if constexpr (std::is_same_v<Scalar, sf::FixedPx>) {
      const auto c = sf::correct_star(t, sf::fixed_from_double<16>(x), sf::fixed_from_double<16>(y));
      v[0] = sf::to_double(c.v.x);
      v[1] = sf::to_double(c.v.y);
      v[2] = sf::to_double(c.v.z);
      status = c.status;
    } else {
      const auto c = sf::correct_star(t, static_cast<Scalar>(x), static_cast<Scalar>(y));
      v[0] = static_cast<double>(c.v.x);
      v[1] = static_cast<double>(c.v.y);
      v[2] = static_cast<double>(c.v.z);
      status = c.status;
      if constexpr (std::is_same_v<Scalar, float>) {
        // Shortest float text: the value the runtime produced, no spurious digits.
        append_number(out, x);
        out += ',';
        append_number(out, y);
        for (int k = 0; k < 3; ++k) {
          out += ',';
          append_number(out, static_cast<float>(v[k]));
        }
        out += ',';
        append_number(out, status);
        out += '\n';
        continue;
      }
    }
    append_number(out, x);
    out += ',';
    append_number(out, y);
    for (int k = 0; k < 3; ++k) {
      out += ',';
      append_number(out, v[k]);
    }
    out += ',';
    append_number(out, status);
    out += '\n';
  }
  return out;
}

static starcal::app::Registration reg{[](CLI::App& app) {
  auto* sub = app.add_subcommand("apply", "Correct centroids with a packed table through the flight runtime");
  auto table = std::make_shared<std::string>();
  auto input = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto scalar = std::make_shared<std::string>();
  sub->add_option("--table", *table, "packed coefficient table (from fit)")->required();
  sub->add_option("input", *input, "CSV with x_px,y_px columns")->required();
  sub->add_option("--out", *out, "output CSV: x_px,y_px,vx,vy,vz,status")->required();
  sub->add_option("--scalar", *scalar, "runtime scalar: f64, f32 or fixed (default: the table's stored kind)");
  sub->callback([=] {
    const auto bytes = starcal::ground::read_table_file(*table);
    starcal::common::TableHeader h;
    const TableStatus hs = starcal::common::parse_table_header(bytes.data(), bytes.size(), h);
    if (hs != TableStatus::kOk) {
      throw std::runtime_error(*table + ":0: not a valid table: " + starcal::common::table_status_name(hs));
    }
    starcal::common::ScalarKind kind = static_cast<starcal::common::ScalarKind>(h.kind);
    if (!scalar->empty()) {
      const auto k = starcal::ground::parse_scalar_kind(*scalar);
      if (!k) throw starcal::app::CommandError("--scalar must be f64, f32 or fixed, not '" + *scalar + "'");
      kind = *k;
    }
    const std::string_view cols[] = {"x_px", "y_px"};
    const auto csv = starcal::ground::read_numeric_csv(*input, cols);
    std::string text;
    switch (kind) {
      case starcal::common::ScalarKind::kF64: text = run<double>(bytes, *table, csv); break;
      case starcal::common::ScalarKind::kF32: text = run<float>(bytes, *table, csv); break;
      case starcal::common::ScalarKind::kFixed: text = run<starcal::flight::FixedPx>(bytes, *table, csv); break;
    }
    starcal::ground::write_file_atomically(*out, std::string_view(text));
  });
}};

}  // namespace
