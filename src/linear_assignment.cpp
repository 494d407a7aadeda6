// Dense linear assignment (Jonker-Volgenant), on doubles and on 32-bit integers: one solver
// driver over two sets of vector kernels.
//
// Invariant of every phase, with u_i implicit: each assigned row i is assigned to a column that
// minimizes cost(i, j) - v_j over j. This is dual feasibility plus complementary slackness with
// u_i = cost(i, x_i) - v_{x_i}, so an assignment of every row is optimal. When columns > rows,
// optimality of the injection also needs v_j = 0 on the columns left free and v_j <= 0
// elsewhere: the rectangular path starts from v = 0 and only ever lowers v on assigned columns
// (assigned columns stay assigned), which keeps both. In the square case v starts at the column
// minima; in both, v only ever decreases afterwards, so reduced costs cost(i, j) - v_j only grow
// and stay >= 0, and so do all tentative distances.
//
// The three inner loops (column minima, the two smallest reduced costs of a row, one Dijkstra
// step) run over whole padded rows, 4 double or 8 int32 columns per AVX2 instruction; padding
// columns cost +inf (integer_padding_cost), so they are never a minimum, and are marked assigned
// so that they never end a search.
#include <isomatch/internal/linear_assignment.h>

#include <algorithm>
#include <limits>

#if defined(__AVX2__)
#include <immintrin.h>
#endif

namespace isomatch {
namespace internal {

namespace {

template <class Value>
struct Two_smallest {
  Value first;
  std::size_t first_column;
  Value second;  // at another column
};

template <class Value>
struct Nearest_column {
  Value distance;
  std::size_t column;
};

// What differs between the two value types outside the vector kernels.
template <class Value>
struct Value_traits;

template <>
struct Value_traits<double> {
  static constexpr double unreached = std::numeric_limits<double>::infinity();
  // A NaN key is never relaxed (no comparison with it is true) and never the nearest.
  static constexpr double scanned = std::numeric_limits<double>::quiet_NaN();
  // The scalar kernels' order of keys, and a key beyond all others.
  static bool nearer(double a, double b) { return a < b; }
  static double farthest() { return std::numeric_limits<double>::infinity(); }
};

template <>
struct Value_traits<std::int32_t> {
  static constexpr std::int32_t unreached = std::numeric_limits<std::int32_t>::max();
  // Keys are >= 0 (see the invariant above): the most negative key is never relaxed
  // (candidate < key is false), and compared unsigned it is above every real key.
  static constexpr std::int32_t scanned = std::numeric_limits<std::int32_t>::min();
  static bool nearer(std::int32_t a, std::int32_t b) {
    return static_cast<std::uint32_t>(a) < static_cast<std::uint32_t>(b);
  }
  static std::int32_t farthest() { return scanned; }
};

template <class Index>
constexpr Index free_slot = -1;
template <class Index>
constexpr Index padding_slot = std::numeric_limits<Index>::max();

// ---------------------------------------------------------------------------------------------
// Vector kernels
// ---------------------------------------------------------------------------------------------

#if defined(__AVX2__)

// b where the lanes of `mask` (a 32-bit comparison) are set, else a. GCC turns a byte blend on
// a comparison into an extra byte comparison; the float blend reads the lanes' sign bits.
inline __m256i select(__m256i a, __m256i b, __m256i mask) {
  return _mm256_castps_si256(_mm256_blendv_ps(_mm256_castsi256_ps(a), _mm256_castsi256_ps(b),
                                              _mm256_castsi256_ps(mask)));
}
inline __m256d select(__m256d a, __m256d b, __m256d mask) { return _mm256_blendv_pd(a, b, mask); }

inline __m256i lanes_below(__m256i a, __m256i b) { return _mm256_cmpgt_epi32(b, a); }
inline __m256d lanes_below(__m256d a, __m256d b) { return _mm256_cmp_pd(a, b, _CMP_LT_OQ); }
inline __m256i lanes_min(__m256i a, __m256i b) { return _mm256_min_epi32(a, b); }
inline __m256d lanes_min(__m256d a, __m256d b) { return _mm256_min_pd(a, b); }

inline __m256i load(const std::int32_t* p) { return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p)); }
inline void store(std::int32_t* p, __m256i x) { _mm256_storeu_si256(reinterpret_cast<__m256i*>(p), x); }
inline __m256i swap_halves(__m256i x) { return _mm256_permute2x128_si256(x, x, 1); }
inline __m256i swap_pairs(__m256i x) { return _mm256_shuffle_epi32(x, 0x4E); }
inline __m256i swap_neighbours(__m256i x) { return _mm256_shuffle_epi32(x, 0xB1); }

// The AVX2 vector of each value type (a template argument of its own would lose its
// attributes), its width, and its loads and stores of values and of column or row indices
// (int64 bit patterns in the double lanes).
template <class Value>
struct Vector_of;
template <>
struct Vector_of<double> {
  using type = __m256d;
  static constexpr std::size_t lanes = 4;
  static type load(const double* p) { return _mm256_loadu_pd(p); }
  static void store(double* p, type x) { _mm256_storeu_pd(p, x); }
  static type index(std::size_t i) { return _mm256_castsi256_pd(_mm256_set1_epi64x(static_cast<std::int64_t>(i))); }
  static void store(std::int64_t* p, type x) { _mm256_storeu_pd(reinterpret_cast<double*>(p), x); }
};
template <>
struct Vector_of<std::int32_t> {
  using type = __m256i;
  static constexpr std::size_t lanes = 8;
  static type load(const std::int32_t* p) { return internal::load(p); }
  static void store(std::int32_t* p, type x) { internal::store(p, x); }
  static type index(std::size_t i) { return _mm256_set1_epi32(static_cast<std::int32_t>(i)); }
};

// Per-lane two smallest values, and the column of the smallest (for doubles as int64 bit
// patterns in the lanes). The kernels keep two of these so that two dependency chains of
// compare-and-blend run in parallel.
template <class Value>
struct Two_smallest_lanes {
  using Lanes = typename Vector_of<Value>::type;
  Lanes first, second, first_column;

  explicit Two_smallest_lanes(Lanes unreached) : first(unreached), second(unreached), first_column() {}

  void update(Lanes h, Lanes column) {
    const Lanes below_first = lanes_below(h, first);
    second = select(lanes_min(second, h), first, below_first);
    first = select(first, h, below_first);
    first_column = select(first_column, column, below_first);
  }

  // Inserts another set's lanes, which hold other columns.
  void fold(Lanes other_first, Lanes other_first_column, Lanes other_second) {
    update(other_first, other_first_column);
    second = lanes_min(second, other_second);
  }
};

// Per-lane nearest column of a Dijkstra step (the first one met among equally near ones).
struct Nearest_lanes {
  __m256d distance = _mm256_set1_pd(std::numeric_limits<double>::infinity());
  __m256d column = _mm256_setzero_pd();

  void update(__m256d k, __m256d index) {
    const __m256d take = _mm256_cmp_pd(k, distance, _CMP_LT_OQ);
    distance = _mm256_blendv_pd(distance, k, take);
    column = _mm256_blendv_pd(column, index, take);
  }
};

inline std::size_t first_lane_index(__m256d lanes) {
  return static_cast<std::size_t>(_mm_cvtsi128_si64(_mm256_castsi256_si128(_mm256_castpd_si256(lanes))));
}

// The smallest and second smallest of row[j] - v[j] over a padded row, at distinct columns (on
// ties the first value met is kept first).
Two_smallest<double> two_smallest_reduced_costs(const double* row, const double* v, std::size_t stride) {
  const __m256d unreached = _mm256_set1_pd(Value_traits<double>::unreached);
  Two_smallest_lanes<double> even(unreached), odd(unreached);
  __m256i index = _mm256_setr_epi64x(0, 1, 2, 3);
  const __m256i four = _mm256_set1_epi64x(4);
  std::size_t j = 0;
  for (; j + 8 <= stride; j += 8) {
    even.update(_mm256_sub_pd(_mm256_loadu_pd(row + j), _mm256_loadu_pd(v + j)),
                _mm256_castsi256_pd(index));
    index = _mm256_add_epi64(index, four);
    odd.update(_mm256_sub_pd(_mm256_loadu_pd(row + j + 4), _mm256_loadu_pd(v + j + 4)),
               _mm256_castsi256_pd(index));
    index = _mm256_add_epi64(index, four);
  }
  if (j < stride)
    even.update(_mm256_sub_pd(_mm256_loadu_pd(row + j), _mm256_loadu_pd(v + j)),
                _mm256_castsi256_pd(index));
  // Fold the lanes together: inserting a partner's two smallest into a lane's keeps the two
  // smallest of both (partners hold disjoint columns), so after folding the odd set in and two
  // lane permutations every lane holds the two smallest of the row.
  even.fold(odd.first, odd.first_column, odd.second);
  even.fold(_mm256_permute2f128_pd(even.first, even.first, 1),
            _mm256_permute2f128_pd(even.first_column, even.first_column, 1),
            _mm256_permute2f128_pd(even.second, even.second, 1));
  even.fold(_mm256_permute_pd(even.first, 5), _mm256_permute_pd(even.first_column, 5),
            _mm256_permute_pd(even.second, 5));
  return {_mm256_cvtsd_f64(even.first), first_lane_index(even.first_column),
          _mm256_cvtsd_f64(even.second)};
}

Two_smallest<std::int32_t> two_smallest_reduced_costs(const std::int32_t* row, const std::int32_t* v,
                                                      std::size_t stride) {
  const __m256i unreached = _mm256_set1_epi32(Value_traits<std::int32_t>::unreached);
  Two_smallest_lanes<std::int32_t> even(unreached), odd(unreached);
  __m256i index = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const __m256i eight = _mm256_set1_epi32(8);
  std::size_t j = 0;
  for (; j + 16 <= stride; j += 16) {
    even.update(_mm256_sub_epi32(load(row + j), load(v + j)), index);
    index = _mm256_add_epi32(index, eight);
    odd.update(_mm256_sub_epi32(load(row + j + 8), load(v + j + 8)), index);
    index = _mm256_add_epi32(index, eight);
  }
  if (j < stride) even.update(_mm256_sub_epi32(load(row + j), load(v + j)), index);
  // Eight lanes: three permutations after folding the odd set in.
  even.fold(odd.first, odd.first_column, odd.second);
  even.fold(swap_halves(even.first), swap_halves(even.first_column), swap_halves(even.second));
  even.fold(swap_pairs(even.first), swap_pairs(even.first_column), swap_pairs(even.second));
  even.fold(swap_neighbours(even.first), swap_neighbours(even.first_column),
            swap_neighbours(even.second));
  return {_mm256_cvtsi256_si32(even.first),
          static_cast<std::size_t>(_mm256_cvtsi256_si32(even.first_column)),
          _mm256_cvtsi256_si32(even.second)};
}

// One Dijkstra step: relaxes the tentative distances `key` of the columns through `row`
// (distance offset + row[j] - v[j]), then returns the nearest unscanned column.
Nearest_column<double> relax_and_find_nearest(const double* row, const double* v, double* key,
                                              std::int64_t* predecessor, std::size_t stride,
                                              double offset, std::int64_t row_index) {
  const __m256d shift = _mm256_set1_pd(offset);
  const __m256d source = _mm256_castsi256_pd(_mm256_set1_epi64x(row_index));
  __m256i index = _mm256_setr_epi64x(0, 1, 2, 3);
  const __m256i four = _mm256_set1_epi64x(4);
  auto relax = [&](std::size_t j, Nearest_lanes& lanes) {
    const __m256d candidate =
        _mm256_add_pd(shift, _mm256_sub_pd(_mm256_loadu_pd(row + j), _mm256_loadu_pd(v + j)));
    __m256d k = _mm256_loadu_pd(key + j);
    const __m256d shorter = _mm256_cmp_pd(candidate, k, _CMP_LT_OQ);
    k = _mm256_blendv_pd(k, candidate, shorter);
    _mm256_storeu_pd(key + j, k);
    double* pred = reinterpret_cast<double*>(predecessor + j);
    _mm256_storeu_pd(pred, _mm256_blendv_pd(_mm256_loadu_pd(pred), source, shorter));
    lanes.update(k, _mm256_castsi256_pd(index));
    index = _mm256_add_epi64(index, four);
  };
  Nearest_lanes even, odd;
  std::size_t j = 0;
  for (; j + 8 <= stride; j += 8) {
    relax(j, even);
    relax(j + 4, odd);
  }
  if (j < stride) relax(j, even);
  even.update(odd.distance, odd.column);
  even.update(_mm256_permute2f128_pd(even.distance, even.distance, 1),
              _mm256_permute2f128_pd(even.column, even.column, 1));
  even.update(_mm256_permute_pd(even.distance, 5), _mm256_permute_pd(even.column, 5));
  return {_mm256_cvtsd_f64(even.distance), first_lane_index(even.column)};
}

// The integer step keeps only the per-lane minimum (an unsigned minimum, which puts scanned
// keys last), then finds its first column in a second pass.
Nearest_column<std::int32_t> relax_and_find_nearest(const std::int32_t* row, const std::int32_t* v,
                                                    std::int32_t* key, std::int32_t* predecessor,
                                                    std::size_t stride, std::int32_t offset,
                                                    std::int32_t row_index) {
  const __m256i shift = _mm256_set1_epi32(offset), source = _mm256_set1_epi32(row_index);
  __m256i even = _mm256_set1_epi32(-1), odd = even;
  // A signed minimum relaxes a key and leaves a scanned one (the most negative) as it is.
  auto relax = [&](std::size_t j, __m256i& nearest) {
    const __m256i candidate = _mm256_add_epi32(shift, _mm256_sub_epi32(load(row + j), load(v + j)));
    const __m256i old_key = load(key + j);
    const __m256i k = _mm256_min_epi32(old_key, candidate);
    store(key + j, k);
    store(predecessor + j, select(load(predecessor + j), source, _mm256_cmpgt_epi32(old_key, candidate)));
    nearest = _mm256_min_epu32(nearest, k);
  };
  std::size_t j = 0;
  for (; j + 16 <= stride; j += 16) {
    relax(j, even);
    relax(j + 8, odd);
  }
  if (j < stride) relax(j, even);
  even = _mm256_min_epu32(even, odd);
  even = _mm256_min_epu32(even, swap_halves(even));
  even = _mm256_min_epu32(even, swap_pairs(even));
  even = _mm256_min_epu32(even, swap_neighbours(even));
  // The first column at that distance: the equality masks of 128 columns at a time as two
  // 64-bit words, without a branch per vector (whose exit would be mispredicted).
  for (std::size_t chunk = 0;; chunk += 128) {
    std::uint64_t low = 0, high = 0;
    const std::size_t end = std::min(stride, chunk + 128);
    for (j = chunk; j < end; j += 8) {
      const std::uint64_t equal = static_cast<unsigned>(
          _mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpeq_epi32(load(key + j), even))));
      if (j - chunk < 64)
        low |= equal << (j - chunk);
      else
        high |= equal << (j - chunk - 64);
    }
    if ((low | high) != 0)
      return {_mm256_cvtsi256_si32(even),
              chunk + static_cast<std::size_t>(low != 0 ? __builtin_ctzll(low) : 64 + __builtin_ctzll(high))};
  }
}

// v_j = min_i cost(i, j) and the first row attaining it, over padded rows: blocks of two vectors
// of columns down all rows, the running minima in registers.
template <class Value, class Index>
void column_minima(const Value* cost, std::size_t n, std::size_t stride, Value* minimum,
                   Index* minimum_row) {
  using Vector = Vector_of<Value>;
  constexpr std::size_t lanes = Vector::lanes;
  for (std::size_t j = 0; j < stride; j += 2 * lanes) {
    const bool two = j + lanes < stride;
    auto m0 = Vector::load(cost + j), m1 = two ? Vector::load(cost + j + lanes) : m0;
    auto r0 = Vector::index(0), r1 = r0;
    for (std::size_t i = 1; i < n; ++i) {
      const Value* row = cost + i * stride + j;
      const auto row_index = Vector::index(i);
      const auto c0 = Vector::load(row);
      const auto below0 = lanes_below(c0, m0);
      m0 = select(m0, c0, below0);
      r0 = select(r0, row_index, below0);
      if (two) {
        const auto c1 = Vector::load(row + lanes);
        const auto below1 = lanes_below(c1, m1);
        m1 = select(m1, c1, below1);
        r1 = select(r1, row_index, below1);
      }
    }
    Vector::store(minimum + j, m0);
    Vector::store(minimum_row + j, r0);
    if (two) {
      Vector::store(minimum + j + lanes, m1);
      Vector::store(minimum_row + j + lanes, r1);
    }
  }
}

#else  // scalar kernels, the same results

template <class Value>
Two_smallest<Value> two_smallest_reduced_costs(const Value* row, const Value* v, std::size_t stride) {
  Two_smallest<Value> t{row[0] - v[0], 0, Value_traits<Value>::unreached};
  for (std::size_t j = 1; j < stride; ++j) {
    const Value h = row[j] - v[j];
    if (h < t.first) {
      t.second = t.first;
      t.first = h;
      t.first_column = j;
    } else {
      t.second = std::min(t.second, h);
    }
  }
  return t;
}

template <class Value, class Index>
Nearest_column<Value> relax_and_find_nearest(const Value* row, const Value* v, Value* key,
                                             Index* predecessor, std::size_t stride, Value offset,
                                             Index row_index) {
  Nearest_column<Value> nearest{Value_traits<Value>::farthest(), 0};
  for (std::size_t j = 0; j < stride; ++j) {
    const Value candidate = offset + (row[j] - v[j]);
    if (candidate < key[j]) {
      key[j] = candidate;
      predecessor[j] = row_index;
    }
    if (Value_traits<Value>::nearer(key[j], nearest.distance)) nearest = {key[j], j};
  }
  return nearest;
}

template <class Value, class Index>
void column_minima(const Value* cost, std::size_t n, std::size_t stride, Value* minimum,
                   Index* minimum_row) {
  std::copy(cost, cost + stride, minimum);
  std::fill(minimum_row, minimum_row + stride, 0);
  for (std::size_t i = 1; i < n; ++i) {
    const Value* row = cost + i * stride;
    for (std::size_t j = 0; j < stride; ++j)
      if (row[j] < minimum[j]) {
        minimum[j] = row[j];
        minimum_row[j] = static_cast<Index>(i);
      }
  }
}

#endif

// The first column other than `excluded` whose reduced cost is `value` (one must exist).
template <class Value>
std::size_t column_with_reduced_cost(const Value* row, const Value* v, Value value,
                                     std::size_t excluded) {
  std::size_t j = 0;
  while (j == excluded || row[j] - v[j] != value) ++j;
  return j;
}

// ---------------------------------------------------------------------------------------------
// Solver phases
// ---------------------------------------------------------------------------------------------

// Column reduction and reduction transfer (square case): v_j = min_i cost(i, j), each row that
// is the minimum of some column takes one of them, and a row that took exactly one column passes
// the slack to its second best column into v, which makes its column less attractive to others.
template <class Value, class Index>
void column_reduction(const Value* cost, std::size_t n, std::size_t stride,
                      Basic_assignment_workspace<Value, Index>& w) {
  auto& v = w.column_dual;
  auto& x = w.row_column;
  auto& y = w.column_row;
  auto& minima = w.column_minima;
  column_minima(cost, n, stride, v.data(), w.predecessor.data());
  // Padding columns keep v = 0, so that their reduced costs stay +inf (not inf - inf).
  std::fill(v.begin() + static_cast<std::ptrdiff_t>(n), v.end(), Value(0));
  minima.assign(n, 0u);
  for (std::size_t j = n; j-- > 0;) {
    const std::size_t i = static_cast<std::size_t>(w.predecessor[j]);
    if (minima[i]++ == 0) {
      x[i] = static_cast<Index>(j);
      y[j] = static_cast<Index>(i);
    }
  }
  w.free_rows.clear();
  for (std::size_t i = 0; i < n; ++i) {
    if (minima[i] == 0) {
      w.free_rows.push_back(i);
    } else if (minima[i] == 1) {
      // The row's reduced cost on its column is 0, the smallest of the row, so the second
      // smallest is the smallest over the other columns.
      v[static_cast<std::size_t>(x[i])] -=
          two_smallest_reduced_costs(cost + i * stride, v.data(), stride).second;
    }
  }
}

// Rectangular start: v = 0, and each row takes its cheapest column when that column is free.
template <class Value, class Index>
void greedy_rows(const Value* cost, std::size_t n, std::size_t stride,
                 Basic_assignment_workspace<Value, Index>& w) {
  auto& x = w.row_column;
  auto& y = w.column_row;
  std::fill(w.column_dual.begin(), w.column_dual.end(), Value(0));
  w.free_rows.clear();
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j =
        two_smallest_reduced_costs(cost + i * stride, w.column_dual.data(), stride).first_column;
    if (y[j] == free_slot<Index>) {
      x[i] = static_cast<Index>(j);
      y[j] = static_cast<Index>(i);
    } else {
      w.free_rows.push_back(i);
    }
  }
}

// Augmenting row reduction, two passes: a free row takes its best column j1 and lowers v_{j1}
// until its second best column is as good, so that the row it displaces finds j1 more expensive
// and moves on. Displaced rows are processed again at once after a strict decrease, else in the
// next pass. Lowering v_{j1} only raises other rows' reduced costs on j1, so the invariant holds
// after every step. Chains of small decreases can be long (and floating point cannot promise
// that they end soon), so a pass re-processes at most as many rows at once as it started with;
// rows still free go to the shortest augmenting paths. A re-processing and a Dijkstra step
// cost the same (one vector pass over a row), and on descriptor costs (r = 100 to 200) this cap
// minimizes their total: a larger one trades few saved steps for many more re-processings.
// Returns false if a dual falls below `lowest_dual`.
template <class Value, class Index>
bool augmenting_row_reduction(const Value* cost, std::size_t stride, Value lowest_dual,
                              Basic_assignment_workspace<Value, Index>& w) {
  auto& v = w.column_dual;
  auto& x = w.row_column;
  auto& y = w.column_row;
  for (int pass = 0; pass < 2 && !w.free_rows.empty(); ++pass) {
    auto& rows = w.free_rows;
    auto& next = w.next_free_rows;
    next.clear();
    std::size_t budget = rows.size();
    std::size_t k = 0;
    while (k < rows.size()) {
      const std::size_t i = rows[k++];
      const Two_smallest<Value> t = two_smallest_reduced_costs(cost + i * stride, v.data(), stride);
      std::size_t j1 = t.first_column;
      Index displaced = y[j1];
      const bool decrease = t.first < t.second;
      if (decrease) {
        v[j1] -= t.second - t.first;
        if (v[j1] < lowest_dual) return false;
      } else if (displaced != free_slot<Index>) {
        // Tie: the second best column is as cheap; take it, it may be free.
        j1 = column_with_reduced_cost(cost + i * stride, v.data(), t.second, j1);
        displaced = y[j1];
      }
      x[i] = static_cast<Index>(j1);
      y[j1] = static_cast<Index>(i);
      if (displaced != free_slot<Index>) {
        x[static_cast<std::size_t>(displaced)] = free_slot<Index>;
        if (decrease && budget > 0) {
          --budget;
          rows[--k] = static_cast<std::size_t>(displaced);
        } else {
          next.push_back(static_cast<std::size_t>(displaced));
        }
      }
    }
    std::swap(w.free_rows, w.next_free_rows);
  }
  return true;
}

// Dijkstra on reduced costs from the free row `root` to the nearest free column, then the dual
// update that keeps the invariant and the augmentation along the path. Returns false if a dual
// falls below `lowest_dual`.
template <class Value, class Index>
bool shortest_augmenting_path(const Value* cost, std::size_t stride, std::size_t root,
                              Value lowest_dual, Basic_assignment_workspace<Value, Index>& w) {
  auto& v = w.column_dual;
  auto& x = w.row_column;
  auto& y = w.column_row;
  auto& key = w.distance;
  auto& scanned = w.scanned;
  auto& scanned_distance = w.scanned_distance;
  std::fill(key.begin(), key.end(), Value_traits<Value>::unreached);
  scanned.clear();
  scanned_distance.clear();
  std::size_t row = root;
  Value offset = 0;  // distance of the column through which `row` is reached, minus u_row
  Nearest_column<Value> nearest;
  for (;;) {
    nearest = relax_and_find_nearest(cost + row * stride, v.data(), key.data(),
                                     w.predecessor.data(), stride, offset,
                                     static_cast<Index>(row));
    if (y[nearest.column] != free_slot<Index>) {
      // A free column as near ends the search now; with many ties (integer or constant costs)
      // this saves whole sweeps over equally near assigned columns. Only worth a look while
      // few columns are free (always, when square).
      if (w.free_columns.size() <= 64)
        for (const std::size_t f : w.free_columns)
          if (key[f] == nearest.distance) {
            nearest.column = f;
            break;
          }
    }
    const std::size_t j = nearest.column;
    if (y[j] == free_slot<Index>) break;
    key[j] = Value_traits<Value>::scanned;
    scanned.push_back(j);
    scanned_distance.push_back(nearest.distance);
    row = static_cast<std::size_t>(y[j]);
    offset = nearest.distance - (cost[row * stride + j] - v[j]);
  }
  for (std::size_t s = 0; s < scanned.size(); ++s) {
    Value& dual = v[scanned[s]];
    dual += scanned_distance[s] - nearest.distance;
    if (dual < lowest_dual) return false;
  }
  auto& free_columns = w.free_columns;
  free_columns.erase(std::find(free_columns.begin(), free_columns.end(), nearest.column));
  std::size_t j = nearest.column;
  for (;;) {
    const std::size_t i = static_cast<std::size_t>(w.predecessor[j]);
    y[j] = static_cast<Index>(i);
    const Index previous = x[i];
    x[i] = static_cast<Index>(j);
    if (i == root) break;
    j = static_cast<std::size_t>(previous);
  }
  return true;
}

// Gives up (false) when a dual falls below `lowest_dual`.
template <class Value, class Index>
bool solve(const Value* cost, std::size_t n, std::size_t m, std::size_t stride, Value lowest_dual,
           std::size_t* row_to_column, Basic_assignment_workspace<Value, Index>& w) {
  w.column_dual.assign(stride, Value(0));
  w.distance.resize(stride);
  w.predecessor.assign(stride, 0);
  w.row_column.assign(n, free_slot<Index>);
  w.column_row.assign(stride, padding_slot<Index>);
  std::fill(w.column_row.begin(), w.column_row.begin() + static_cast<std::ptrdiff_t>(m), free_slot<Index>);
  if (m == 1) {
    w.row_column[0] = 0;
  } else {
    if (n == m)
      column_reduction(cost, n, stride, w);
    else
      greedy_rows(cost, n, stride, w);
    if (!augmenting_row_reduction(cost, stride, lowest_dual, w)) return false;
    w.free_columns.clear();
    for (std::size_t j = 0; j < m; ++j)
      if (w.column_row[j] == free_slot<Index>) w.free_columns.push_back(j);
    for (std::size_t i = 0; i < n; ++i)
      if (w.row_column[i] == free_slot<Index> &&
          !shortest_augmenting_path(cost, stride, i, lowest_dual, w))
        return false;
  }
  for (std::size_t i = 0; i < n; ++i) row_to_column[i] = static_cast<std::size_t>(w.row_column[i]);
  return true;
}

}  // namespace

double solve_dense_assignment(const double* cost, std::size_t n, std::size_t m,
                              std::size_t stride, std::size_t* row_to_column,
                              Assignment_workspace& w) {
  solve(cost, n, m, stride, -std::numeric_limits<double>::infinity(), row_to_column, w);
  double total = 0.;
  for (std::size_t i = 0; i < n; ++i) total += cost[i * stride + row_to_column[i]];
  return total;
}

bool solve_integer_assignment(const std::int32_t* cost, std::size_t n, std::size_t m,
                              std::size_t stride, std::size_t* row_to_column,
                              Integer_assignment_workspace& w, std::int64_t* total,
                              std::int32_t lowest_dual) {
  if (!solve(cost, n, m, stride, lowest_dual, row_to_column, w)) return false;
  std::int64_t sum = 0;
  for (std::size_t i = 0; i < n; ++i) sum += cost[i * stride + row_to_column[i]];
  *total = sum;
  return true;
}

}  // namespace internal
}  // namespace isomatch
