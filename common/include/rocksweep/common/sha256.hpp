#pragma once
// SHA-256 (OpenSSL EVP), here because several modules hash: the sweep's job ids and result
// checksums, and the studies' registered protocol files (the report carries the file's hash).
#include <array>
#include <string>
#include <string_view>

namespace rocksweep::common {

// The 32-byte digest of `bytes`. Throws std::runtime_error when OpenSSL fails.
std::array<unsigned char, 32> sha256Digest(std::string_view bytes);

// Lower-case hex SHA-256 of `bytes`, 64 digits.
std::string sha256Hex(std::string_view bytes);

}  // namespace rocksweep::common
