#pragma once
// Number of members of an aggregate, found at compile time as the largest N for which
// T{any, ..., any} (N initialisers) is well formed (the Boost.PFR technique). Lets a test notice a
// field added to params.hpp that the JSON serializer does not know about.

#include <cstddef>
#include <utility>

namespace quadmc::test {

struct AnyField {
  template <class T>
  operator T() const;  // declared only: used in unevaluated contexts
};

template <class T, std::size_t... I>
constexpr bool constructible_with(std::index_sequence<I...>) {
  return requires {
    T{(void(I), AnyField{})...};
  };
}

template <class T, std::size_t N = 0>
constexpr std::size_t field_count() {
  if constexpr (constructible_with<T>(std::make_index_sequence<N + 1>{}))
    return field_count<T, N + 1>();
  else
    return N;
}

}  // namespace quadmc::test
