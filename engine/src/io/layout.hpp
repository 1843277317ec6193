#pragma once
// Internal to the io module: what the writer, the reader and the partial file share about the
// results layout (schemas/results.md).

#include <cstdint>
#include <string>
#include <vector>

#include "quadmc/io/h5.hpp"
#include "quadmc/io/results.hpp"

namespace quadmc::io::layout {

inline constexpr std::size_t kMinVariantNameLength = 64;  // the name field of /runs/variants

bool factor_value(const Factors& f, std::size_t i);
void set_factor(Factors& f, std::size_t i, bool value);

// /runs/variants: one compound row per variant (name, one uint8 per toggle, reference flag).
// The name field holds the longest name whole (at least 64 bytes, NUL padded).
std::size_t variant_name_length(const std::vector<VariantInfo>& variants);
h5::Handle variant_type(std::size_t name_length);
std::vector<char> variant_records(const Results& r, std::size_t name_length);

// Every attribute and dataset but /trajectories.
void write_everything(hid_t file, const Results& r, const h5::Storage& storage);

std::string now_utc();
bool bits_equal(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace quadmc::io::layout
