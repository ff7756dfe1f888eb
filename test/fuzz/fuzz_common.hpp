#pragma once
#include <cstddef>
#include <cstdint>
#include <string>

#include "lang/source.hpp"

namespace labseq::fuzz {

inline lang::SourceFile sourceFrom(const uint8_t* data, std::size_t size) {
  return lang::SourceFile("fuzz.seq", std::string(reinterpret_cast<const char*>(data), size));
}

}  // namespace labseq::fuzz
