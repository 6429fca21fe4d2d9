#pragma once
// Base64 (RFC 4648, section 4: the standard alphabet with '=' padding), for data: URIs in
// self-contained HTML pages (the run report's pictures).
#include <cstdint>
#include <span>
#include <string>

namespace mogras {

std::string base64_encode(std::span<const std::uint8_t> bytes);

}  // namespace mogras
