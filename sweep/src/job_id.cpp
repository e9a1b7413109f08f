#include <rocksweep/sweep/canonical_json.hpp>
#include <rocksweep/sweep/job_id.hpp>

#include <array>
#include <memory>
#include <stdexcept>

#include <openssl/evp.h>

namespace rocksweep::sweep {
namespace {

std::array<unsigned char, 32> sha256(std::string_view bytes) {
  std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)> ctx(EVP_MD_CTX_new(), &EVP_MD_CTX_free);
  std::array<unsigned char, 32> digest{};
  unsigned int len = 0;
  if (!ctx || EVP_DigestInit_ex(ctx.get(), EVP_sha256(), nullptr) != 1 ||
      EVP_DigestUpdate(ctx.get(), bytes.data(), bytes.size()) != 1 || EVP_DigestFinal_ex(ctx.get(), digest.data(), &len) != 1 ||
      len != digest.size())
    throw std::runtime_error("SHA-256 failed (OpenSSL)");
  return digest;
}

}  // namespace

std::string sha256Hex(std::string_view bytes) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(64);
  for (unsigned char b : sha256(bytes)) {
    out.push_back(kHex[b >> 4]);
    out.push_back(kHex[b & 15]);
  }
  return out;
}

std::string jobId(const nlohmann::json& resolved_scene, std::string_view model_version) {
  // The separator cannot occur in canonical JSON text outside a string, so no two
  // (scene, version) pairs share an input.
  std::string input = canonicalDump(resolved_scene);
  input += "\n#model_version=";
  input += model_version;
  return sha256Hex(input);
}

std::uint64_t replicateSeed(const nlohmann::json& scene_without_seed, std::int64_t replicate) {
  std::string input = canonicalDump(scene_without_seed) + "\n#replicate=" + std::to_string(replicate);
  const auto d = sha256(input);
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = (v << 8) | d[static_cast<std::size_t>(i)];
  return v >> 11;  // 53 bits: exact in a double and inside the schema's seed range
}

}  // namespace rocksweep::sweep
