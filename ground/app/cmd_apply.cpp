// starcal apply --table T.bin IN.csv --out OUT.csv [--scalar f64|f32|fixed] [--columns x_px=X,y_px=Y]
// Corrects every centroid of IN.csv THROUGH THE FLIGHT RUNTIME (TableStore +
// correct_star in the chosen scalar; default: the table's stored kind) and
// writes one row per input row, same order: every input column as it was
// (x_px, y_px stay the measured centroid), then
// xc_px,yc_px,vx,vy,vz,status,status_names. xc/yc is the corrected centroid
// x + Δ; status is the StarStatus bit set of common/status.hpp and
// status_names its bit names joined by '|' ("ok" for 0).
// The temperature (a table with a temperature model): --temperature T for
// every row, else each row's temperature_c column (a row without a finite
// one is refused, naming its line); the optics are those at that temperature
// (flight::optics_at), and status carries temperature_outside_calibration
// (64) where the temperature was clamped to the table's range. A table
// without a temperature model ignores the temperature (same answers).
// A table with a star-weight block also gets sigma_x_arcsec,sigma_y_arcsec
// after status_names: the 1σ of the star's direction per sensor axis, read
// from its cell (flight::correct_star_weighted); 0 for a star without a cell
// (non-finite centroid). A table without the block writes neither column.
#include <charconv>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "command.hpp"
#include "scalar_option.hpp"
#include "turntable_format_option.hpp"
#include "starcal/common/table_header.hpp"
#include "starcal/flight/fixed_convert.hpp"
#include "starcal/flight/runtime.hpp"
#include "starcal/ground/io/atomic_file.hpp"
#include "starcal/ground/io/csv.hpp"
#include "starcal/ground/io/csv_records.hpp"
#include "starcal/ground/io/status_names.hpp"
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

// The columns apply adds after the input's own, in this order. A column of
// this list that the input already has is written in place (not repeated).
constexpr std::string_view kAdded[] = {"xc_px", "yc_px",        "vx",           "vy",
                                       "vz",    "status",       "status_names", "sigma_x_arcsec",
                                       "sigma_y_arcsec"};
constexpr std::size_t kAddedCount = sizeof kAdded / sizeof kAdded[0];
/// The added columns of a table without a star-weight block (no sigma columns).
constexpr std::size_t kAddedWithoutSigma = kAddedCount - 2u;

struct StarText {
  std::string fields[kAddedCount];
};

template <typename V, typename T>
std::string number_text(T v) {
  std::string s;
  append_number(s, static_cast<V>(v));
  return s;
}

/// One star with the table's own optics (frame == nullptr) or a frame's.
template <typename Scalar, typename Table>
auto correct_one(const Table& t, const starcal::flight::FrameOptics<Scalar>* frame, Scalar x, Scalar y) {
  return frame == nullptr ? starcal::flight::correct_star_weighted(t, x, y)
                          : starcal::flight::correct_star_weighted(t, *frame, x, y);
}

template <typename Scalar>
StarText correct(const auto& t, const starcal::flight::FrameOptics<Scalar>* frame, double x, double y) {
  namespace sf = starcal::flight;
  StarText o;
  double c[7];
  unsigned status = 0;
  if constexpr (std::is_same_v<Scalar, sf::FixedPx>) {
    const auto w = correct_one<Scalar>(t, frame, sf::fixed_from_double<16>(x), sf::fixed_from_double<16>(y));
    const auto& r = w.star;
    c[5] = static_cast<double>(w.sigma_x) / 65536.0;  // Q16 arcsec
    c[6] = static_cast<double>(w.sigma_y) / 65536.0;
    c[0] = sf::to_double(r.x_px);
    c[1] = sf::to_double(r.y_px);
    c[2] = sf::to_double(r.v.x);
    c[3] = sf::to_double(r.v.y);
    c[4] = sf::to_double(r.v.z);
    status = r.status;
  } else {
    // Saturating: a finite centroid beyond float's range is off the detector, as in double.
    const auto w =
        correct_one<Scalar>(t, frame, sf::centroid_from_double<Scalar>(x), sf::centroid_from_double<Scalar>(y));
    const auto& r = w.star;
    c[5] = static_cast<double>(w.sigma_x);
    c[6] = static_cast<double>(w.sigma_y);
    c[0] = static_cast<double>(r.x_px);
    c[1] = static_cast<double>(r.y_px);
    c[2] = static_cast<double>(r.v.x);
    c[3] = static_cast<double>(r.v.y);
    c[4] = static_cast<double>(r.v.z);
    status = r.status;
  }
  for (int k = 0; k < 5; ++k) {
    // float: the shortest float text, the value the runtime produced without spurious digits.
    o.fields[k] = std::is_same_v<Scalar, float> ? number_text<float>(c[k]) : number_text<double>(c[k]);
  }
  o.fields[5] = std::to_string(status);
  o.fields[6] = starcal::ground::star_status_names(static_cast<starcal::common::StarStatus>(status));
  o.fields[7] = number_text<double>(c[5]);  // exact: σ is a multiple of 2^-8 arcsec
  o.fields[8] = number_text<double>(c[6]);
  return o;
}

/// Where each row's temperature comes from: none (the table's own optics),
/// one for every row (--temperature), or the row's temperature_c column.
struct TemperatureSource {
  bool given = false;
  double every_row = 0.0;
  std::size_t column = 0;  ///< valid when has_column
  bool has_column = false;
};

/// The frame of one row at temperature t (°C, finite).
template <typename Scalar>
void make_frame(const auto& t, double t_c, starcal::flight::FrameOptics<Scalar>& frame) {
  namespace sf = starcal::flight;
  Scalar v{};
  if constexpr (std::is_same_v<Scalar, sf::FixedPx>) {
    v = sf::fixed_from_double<16>(t_c);  // saturates beyond ±32768 °C: clamped to the range either way
  } else {
    v = static_cast<Scalar>(t_c < -1e30 ? -1e30 : (t_c > 1e30 ? 1e30 : t_c));
  }
  if (sf::optics_at(t, v, frame) != TableStatus::kOk) throw std::logic_error("optics_at refused a finite temperature");
}

template <typename Scalar>
std::string run(const std::vector<std::uint8_t>& bytes, const std::string& table_path,
                const starcal::ground::CsvRecords& rec, const starcal::ground::CsvColumns& csv,
                const std::string& input_path, const TemperatureSource& temp) {
  namespace sf = starcal::flight;
  using starcal::ground::csv_field;
  auto store = std::make_unique<sf::TableStore<Scalar, kCap, kCap>>();
  const TableStatus st = store->load_and_activate(bytes.data(), bytes.size());
  if (st != TableStatus::kOk) {
    throw std::runtime_error(table_path + ": the flight runtime refuses the table: " +
                             starcal::common::table_status_name(st));
  }
  auto reader = store->acquire();
  const auto& t = *reader.table();
  const std::size_t added = t.sigma.cells != 0 ? kAddedCount : kAddedWithoutSigma;
  // Where each added column goes: an input column of the same name, or a new one at the end.
  std::size_t in_place[kAddedCount];
  std::string out;
  for (std::size_t c = 0; c < rec.header.size(); ++c) {
    if (c) out += ',';
    out += csv_field(rec.header[c]);
  }
  for (std::size_t k = 0; k < added; ++k) {
    in_place[k] = rec.header.size();
    for (std::size_t c = 0; c < rec.header.size(); ++c) {
      if (rec.header[c] == kAdded[k]) in_place[k] = c;
    }
    if (in_place[k] == rec.header.size()) {
      if (!out.empty()) out += ',';
      out += kAdded[k];
    }
  }
  out += '\n';
  out.reserve(out.size() + (96 + 16 * rec.header.size()) * csv.rows());
  sf::FrameOptics<Scalar> frame;
  if (temp.given) make_frame<Scalar>(t, temp.every_row, frame);
  for (std::size_t r = 0; r < csv.rows(); ++r) {
    if (!temp.given && temp.has_column) {
      double t_c = 0.0;
      const std::string& field = temp.column < rec.rows[r].size() ? rec.rows[r][temp.column] : std::string();
      if (!starcal::ground::parse_finite_double(field, t_c)) {
        throw std::runtime_error(input_path + ":" + std::to_string(rec.line_numbers[r]) +
                                 ": temperature_c is not a finite number ('" + field +
                                 "'); the table has a temperature model (or give --temperature for every row)");
      }
      make_frame<Scalar>(t, t_c, frame);
    }
    const bool framed = temp.given || temp.has_column;
    StarText s = correct<Scalar>(t, framed ? &frame : nullptr, csv.columns[0][r], csv.columns[1][r]);
    std::vector<std::string> row = rec.rows[r];
    std::string tail;
    for (std::size_t k = 0; k < added; ++k) {
      if (in_place[k] < row.size()) {
        row[in_place[k]] = std::move(s.fields[k]);
      } else {
        tail += ',';
        tail += s.fields[k];
      }
    }
    for (std::size_t c = 0; c < row.size(); ++c) {
      if (c) out += ',';
      out += csv_field(row[c]);
    }
    out += row.empty() && !tail.empty() ? tail.substr(1) : tail;
    out += '\n';
  }
  return out;
}

}  // namespace

void starcal::app::add_apply_command(CLI::App& app) {
  auto* sub = app.add_subcommand("apply", "Correct centroids with a packed table through the flight runtime");
  auto table = std::make_shared<std::string>();
  auto input = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto scalar = std::make_shared<std::string>();
  sub->add_option("--table", *table, "packed coefficient table (from fit)")->required();
  sub->add_option("input", *input, "CSV with x_px,y_px columns (other columns are copied to the output)")->required();
  sub->add_option("--out", *out,
                  "output CSV: the input columns, then xc_px,yc_px,vx,vy,vz,status,status_names (and "
                  "sigma_x_arcsec,sigma_y_arcsec when the table has a star-weight block)")
      ->required();
  starcal::app::add_scalar_option(sub, *scalar, "runtime scalar: f64, f32 or fixed (default: the table's stored kind)");
  auto columns = std::make_shared<std::string>();
  constexpr std::string_view kStarColumns[] = {"x_px", "y_px", "temperature_c"};
  starcal::app::add_columns_option(sub, *columns, kStarColumns,
                                   "the file's own names of the centroid columns, e.g. x_px=X,y_px=Y");
  auto temperature = std::make_shared<double>(0.0);
  auto* temp_opt = sub->add_option("--temperature", *temperature,
                                   "°C of every row, for a table with a temperature model (default: each row's "
                                   "temperature_c column)")
                        // the whole text one finite number: "" or "0x14" is not 0 or 20 °C
                        ->check(starcal::app::finite_in(-273.15, 1000.0));
  sub->callback([=] {
    const starcal::ground::FileRole inputs[] = {{*table, "table"}, {*input, "input CSV"}};
    const starcal::ground::FileRole outputs[] = {{*out, "output CSV"}};
    starcal::ground::check_output_paths(inputs, outputs);  // before reading: --out must not be an input
    const auto bytes = starcal::ground::read_table_file(*table);
    starcal::common::TableHeader h;
    const TableStatus hs = starcal::common::parse_table_header(bytes.data(), bytes.size(), h);
    if (hs != TableStatus::kOk) {
      throw std::runtime_error(*table + ": not a valid table: " + starcal::common::table_status_name(hs));
    }
    starcal::common::ScalarKind kind = static_cast<starcal::common::ScalarKind>(h.kind);
    if (!scalar->empty()) kind = starcal::app::scalar_kind(*scalar);
    const auto names = starcal::app::turntable_format(*columns, "deg").columns;
    const std::string_view cols[] = {names.in_file("x_px"), names.in_file("y_px")};
    const auto rec = starcal::ground::read_csv_records(*input);
    const auto csv = starcal::ground::numeric_columns(rec, cols);
    // The temperature: --temperature, else the temperature_c column; a
    // table with a temperature model needs one of them.
    TemperatureSource temp;
    temp.given = temp_opt->count() > 0;
    temp.every_row = *temperature;
    if (temp.given && !std::isfinite(temp.every_row)) throw std::runtime_error("--temperature must be a finite number (°C)");
    const bool has_model = starcal::ground::read_thermal_block(bytes).has_value();
    for (std::size_t c = 0; c < rec.header.size(); ++c) {
      if (starcal::ground::same_column_name(rec.header[c], names.in_file("temperature_c"))) {
        temp.column = c;
        temp.has_column = has_model;  // a table without a model: the column is only copied, as before
      }
    }
    if (has_model && !temp.given && !temp.has_column) {
      throw std::runtime_error(*table + ": the table has a temperature model: give --temperature, or a temperature_c "
                               "column in " + *input);
    }
    std::string text;
    switch (kind) {
      case starcal::common::ScalarKind::kF64: text = run<double>(bytes, *table, rec, csv, *input, temp); break;
      case starcal::common::ScalarKind::kF32: text = run<float>(bytes, *table, rec, csv, *input, temp); break;
      case starcal::common::ScalarKind::kFixed:
        text = run<starcal::flight::FixedPx>(bytes, *table, rec, csv, *input, temp);
        break;
    }
    starcal::ground::write_file_atomically(*out, std::string_view(text), inputs);
  });
}
