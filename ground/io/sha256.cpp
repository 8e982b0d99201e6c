#include "starcal/ground/io/sha256.hpp"

#include <openssl/evp.h>

#include <stdexcept>

namespace starcal::ground {

namespace {

// OpenSSL reports failure by return value; here it can only mean that
// libcrypto could not allocate or has no SHA-256, never bad input.
void require(int ok, const char* what) {
  if (ok != 1) throw std::runtime_error(std::string("SHA-256: OpenSSL ") + what + " failed");
}

}  // namespace

void Sha256::FreeContext::operator()(evp_md_ctx_st* c) const { EVP_MD_CTX_free(c); }

Sha256::Sha256() : ctx_(EVP_MD_CTX_new()) {
  require(ctx_ != nullptr ? 1 : 0, "EVP_MD_CTX_new");
  require(EVP_DigestInit_ex(ctx_.get(), EVP_sha256(), nullptr), "EVP_DigestInit_ex");
}

void Sha256::update(std::span<const std::uint8_t> bytes) {
  if (finished_) throw std::logic_error("SHA-256: update after digest");
  if (bytes.empty()) return;
  require(EVP_DigestUpdate(ctx_.get(), bytes.data(), bytes.size()), "EVP_DigestUpdate");
}

void Sha256::update(std::string_view text) {
  update(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
}

std::array<std::uint8_t, 32> Sha256::digest() {
  if (finished_) throw std::logic_error("SHA-256: digest taken twice");
  finished_ = true;
  std::array<std::uint8_t, 32> out{};
  unsigned int n = 0;
  require(EVP_DigestFinal_ex(ctx_.get(), out.data(), &n), "EVP_DigestFinal_ex");
  require(n == out.size() ? 1 : 0, "EVP_DigestFinal_ex (length)");
  return out;
}

std::string Sha256::hex_digest() {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string s;
  for (std::uint8_t b : digest()) {
    s += kHex[b >> 4];
    s += kHex[b & 15];
  }
  return s;
}

std::string sha256_hex(std::span<const std::uint8_t> bytes) {
  Sha256 h;
  h.update(bytes);
  return h.hex_digest();
}

std::string sha256_hex(std::string_view text) {
  Sha256 h;
  h.update(text);
  return h.hex_digest();
}

}  // namespace starcal::ground
