#include "starcal/ground/table/report_trace.hpp"

#include <cstdio>
#include <ctime>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include "starcal/common/crc32.hpp"
#include "starcal/common/table_header.hpp"
#include "starcal/ground/io/sha256.hpp"
#include "starcal/ground/table/table_report.hpp"

#ifndef STARCAL_VERSION
#error "STARCAL_VERSION must be defined by the build (CMake's project version)"
#endif

namespace starcal::ground {

std::string_view starcal_version() { return STARCAL_VERSION; }

InputFileFacts input_file_facts(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ":0: cannot open for reading");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw std::runtime_error(path.string() + ":0: read error");
  InputFileFacts f;
  f.path = path.string();
  f.sha256 = sha256_hex(text);
  bool header = false;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) nl = text.size();
    std::string_view line(text.data() + pos, nl - pos);
    pos = nl + 1;
    if (!header && line.size() >= 3 && line.substr(0, 3) == "\xEF\xBB\xBF") line.remove_prefix(3);
    while (!line.empty() && (line.front() == ' ' || line.front() == '\t')) line.remove_prefix(1);
    while (!line.empty() && (line.back() == ' ' || line.back() == '\t' || line.back() == '\r')) line.remove_suffix(1);
    if (line.empty() || line.front() == '#') continue;
    if (!header) {
      header = true;
      continue;
    }
    ++f.rows;
  }
  return f;
}

nlohmann::json to_json(const InputFileFacts& f) { return {{"path", f.path}, {"sha256", f.sha256}, {"rows", f.rows}}; }

std::string crc32_hex(std::uint32_t crc) {
  char b[9];
  std::snprintf(b, sizeof b, "%08x", static_cast<unsigned>(crc));
  return b;
}

nlohmann::json table_facts_json(std::string_view path, std::span<const std::uint8_t> bytes) {
  nlohmann::json j;
  j["path"] = std::string(path);
  j["bytes"] = bytes.size();
  common::TableHeader h;
  const common::TableStatus hs = common::parse_table_header(bytes.data(), bytes.size(), h);
  if (hs == common::TableStatus::kOk) {
    j["scalar"] = scalar_kind_name(h.kind);
    j["crc32"] = crc32_hex(h.stored_crc);
    j["crc32_ok"] = common::table_crc_ok(bytes.data(), h);
    j["format_version"] = h.version;
    j["detector"] = {{"width_px", h.detector_width}, {"height_px", h.detector_height}};
    j["mesh"] = {{"nx", h.nx}, {"ny", h.ny}};
  } else {
    j["scalar"] = nullptr;
    j["crc32"] = nullptr;
  }
  const TableCheck check = check_table(bytes);
  j["loads"] = {{"f64", common::table_status_name(check.as_f64)},
                {"f32", common::table_status_name(check.as_f32)},
                {"fixed", common::table_status_name(check.as_fixed)}};
  j["verdict"] = common::table_status_name(check.status);
  return j;
}

std::string utc_now_iso8601() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return b;
}

}  // namespace starcal::ground
