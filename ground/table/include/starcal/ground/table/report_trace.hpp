// What ties a report to what produced it: the program version, the report's
// schema version, the inputs (path, SHA-256, data rows) and the table (path,
// size, scalar, CRC-32 as stored in it). `fit` writes these into its report;
// `inspect --json` prints the same table facts, from the same function.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace starcal::ground {

/// Version of the report's layout; raised when a key changes meaning or goes.
inline constexpr int kReportSchemaVersion = 2;

/// The project version (CMake's project(VERSION)), e.g. "0.1.0".
std::string_view starcal_version();

struct InputFileFacts {
  std::string path;
  std::string sha256;    ///< of the file's bytes, 64 lowercase hex digits
  std::size_t rows = 0;  ///< data rows: lines that are neither blank, comment nor the header
};
/// Reads the file; throws std::runtime_error("PATH:0: reason") when it cannot.
InputFileFacts input_file_facts(const std::filesystem::path& path);
nlohmann::json to_json(const InputFileFacts& f);

/// 8 lowercase hex digits.
std::string crc32_hex(std::uint32_t crc);

/// path, bytes, scalar, crc32 (the CRC stored in the table), crc32_ok,
/// format_version, detector, mesh, and the verdict of the flight decoder.
nlohmann::json table_facts_json(std::string_view path, std::span<const std::uint8_t> bytes);

/// The time now, UTC, ISO 8601 to the second ("2026-12-17T19:45:00Z").
std::string utc_now_iso8601();

}  // namespace starcal::ground
