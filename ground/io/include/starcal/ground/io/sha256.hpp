// SHA-256 (FIPS 180-4) of a byte string, as 64 lowercase hex digits: the
// checksum a report records for each input file, comparable with `sha256sum`.
// Computed by OpenSSL's EVP digest (libcrypto): a maintained, tested
// implementation rather than one of our own.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>

struct evp_md_ctx_st;  // OpenSSL's EVP_MD_CTX, kept out of this header

namespace starcal::ground {

class Sha256 {
 public:
  Sha256();
  void update(std::span<const std::uint8_t> bytes);
  void update(std::string_view text);
  std::array<std::uint8_t, 32> digest();  ///< finishes; the object must not be updated afterwards
  std::string hex_digest();

 private:
  struct FreeContext {
    void operator()(evp_md_ctx_st* c) const;
  };
  std::unique_ptr<evp_md_ctx_st, FreeContext> ctx_;
  bool finished_ = false;
};

std::string sha256_hex(std::span<const std::uint8_t> bytes);
std::string sha256_hex(std::string_view text);

}  // namespace starcal::ground
