#pragma once
// SHA-256 (FIPS 180-4) of a byte string, as 64 lowercase hex digits: the study fingerprint that
// resume and merge check. Self-contained so the engine needs no crypto library.

#include <string>
#include <string_view>

namespace quadmc::io {

std::string sha256_hex(std::string_view bytes);

}  // namespace quadmc::io
