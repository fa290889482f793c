#pragma once
// SHA-256 (FIPS 180-4) of a byte string, as lowercase hex, through OpenSSL's EVP interface. Used
// for the model artifact's checksum over its canonical content.
#include <string>
#include <string_view>

namespace annulus::rom {

std::string sha256Hex(std::string_view bytes);

}  // namespace annulus::rom
