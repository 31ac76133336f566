#pragma once

#include <cstddef>
#include <type_traits>

namespace modalfold {

/// One row of a table that maps an enum's values to something else (a name, another enum):
/// the table reads as the list it is, and one lookup serves every such mapping.
template <class Key, class Value>
struct TableRow {
  Key key;
  Value value;
};

/// The value of `key` in `table`, or `fallback` where the table has no row for it (a value
/// cast from an out-of-range integer, e.g. off the wire).
template <class Key, class Value, std::size_t N>
constexpr Value lookup_or(const TableRow<Key, Value> (&table)[N], Key key,
                          std::type_identity_t<Value> fallback) {
  for (const TableRow<Key, Value>& row : table) {
    if (row.key == key) return row.value;
  }
  return fallback;
}

}  // namespace modalfold
