#pragma once
// The neighbour list's saved fields, one row each: the checkpoint section
// that holds it, the member (NeighborListState's host vectors and
// NeighborList's device arrays are named alike) and how long it is. Saving
// and restoring a list, the state views and the checkpoint's writer and
// reader all walk this one table, so a new field is one row here
// (docs/checkpoint-format.md lists the sections).
#include <cstddef>

namespace winnow {

enum class ListFieldLength {
  particles,       // one per particle
  rows,            // particles + 1 (CSR row starts)
  pairs,           // one per pair
  optional_pairs,  // one per pair, or none (the rolling springs: only EPSD keeps them)
};

// visit(section, a.field, b.field, length) for every field, in the order the
// checkpoint writes them; `a` and `b` are lists of either kind (or the same
// object twice).
template <class A, class B, class Visit>
void for_each_list_field(A& a, B& b, Visit&& visit) {
  visit("nl.pos_at_build", a.pos_at_build, b.pos_at_build, ListFieldLength::particles);
  visit("nl.row_start", a.row_start, b.row_start, ListFieldLength::rows);
  visit("nl.partner", a.partner, b.partner, ListFieldLength::pairs);
  visit("nl.rev_start", a.reverse_start, b.reverse_start, ListFieldLength::rows);
  visit("nl.rev_pair", a.reverse_pair, b.reverse_pair, ListFieldLength::pairs);
  visit("nl.shear", a.shear, b.shear, ListFieldLength::pairs);
  visit("nl.rolling", a.rolling_spring, b.rolling_spring, ListFieldLength::optional_pairs);
  visit("nl.touching", a.touching, b.touching, ListFieldLength::pairs);
}

// visit(section, l.field, length) for every field of one list.
template <class List, class Visit>
void for_each_list_field(List& l, Visit&& visit) {
  for_each_list_field(l, l, [&](const char* section, auto& field, auto&, ListFieldLength length) {
    visit(section, field, length);
  });
}

// The length a field of `length` must have for n particles and m pairs.
inline std::size_t list_field_size(ListFieldLength length, std::size_t n, std::size_t m) {
  switch (length) {
    case ListFieldLength::particles: return n;
    case ListFieldLength::rows: return n + 1;
    case ListFieldLength::pairs:
    case ListFieldLength::optional_pairs: return m;
  }
  return 0;
}

}  // namespace winnow
