#pragma once
// `quadmc info`: a plain-text summary of a results file (study, runs, statuses, per-variant
// metric means over the runs that flew the whole scenario).

#include <iosfwd>

#include "quadmc/io/results.hpp"

namespace quadmc::runner {

void print_info(const io::Results& r, std::ostream& os);

}  // namespace quadmc::runner
