#pragma once
// Arrays that a stage keeps from one call to the next (the neighbour build's lists and
// scratch, the force pass's spill slots). A fresh array of a large pack costs its page
// faults again at every call (hundreds of MB at 10^6 disks); a kept one that must grow is
// given an eighth more than it needs, so a list a little longer next time fits.
#include <cstddef>

namespace wetdem::buf {

/// Room for n elements: when v has less, its contents are dropped first (not copied) and
/// n + n/8 are reserved. The elements v keeps are unspecified afterwards.
template <class V>
void reserve_with_room(V& v, std::size_t n) {
  if (v.capacity() < n) {
    v.clear();
    v.reserve(n + n / 8);
  }
}

/// v of size n, its elements to be written whole by the caller (stale values stay until then).
template <class V>
void resize_for_overwrite(V& v, std::size_t n) {
  reserve_with_room(v, n);
  v.resize(n);
}

/// v as n copies of x, in the memory it has when that is enough.
template <class V, class T>
void assign_with_room(V& v, std::size_t n, const T& x) {
  reserve_with_room(v, n);
  v.assign(n, x);
}

}  // namespace wetdem::buf
