#include <isomatch/internal/supernodal_factorization.h>

#include <Eigen/Dense>
#include <Eigen/OrderingMethods>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace isomatch {
namespace internal {
namespace {

using Sparse = Eigen::SparseMatrix<double>;

/// Fronts up to this many columns are eliminated one column at a time over the whole front:
/// most supernodes of a mesh's factor are one to three columns wide (32,722 supernodes for
/// michael0's 52,565 columns), where the set-up of the blocked kernels costs more than the
/// arithmetic (michael0: 17.0 ms with the blocked kernels for every front, 12.0 ms with this
/// path up to 4 columns, 12.2 ms up to 8).
constexpr int narrow_front = 4;

void require_compressed_square(const Sparse& matrix, const char* who) {
  if (matrix.rows() != matrix.cols() || !matrix.isCompressed())
    throw std::invalid_argument(std::string(who) + ": the matrix must be square and compressed");
}

}  // namespace

Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> fill_reducing_ordering(const Sparse& symmetric) {
  // As SimplicialCholeskyBase::ordering: AMD on the pattern of both triangles gives the inverse
  // permutation. Eigen's AMD routine itself, without AMDOrdering's first step, which forms the
  // pattern of A^T + A: for a symmetric matrix that is A's own, and forming it had been an eighth
  // of the ordering (1.2 of 9.5 ms on cat7). The routine works in the arrays of its argument.
  Sparse workspace = symmetric;
  workspace.makeCompressed();
  Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> inverse;
  Eigen::internal::minimum_degree_ordering(workspace, inverse);
  return inverse.inverse();
}

Supernodal_structure::Supernodal_structure(const Sparse& symmetric) {
  require_compressed_square(symmetric, "Supernodal_structure");
  const int n = static_cast<int>(symmetric.cols());
  const int* outer = symmetric.outerIndexPtr();
  const int* inner = symmetric.innerIndexPtr();
  m_size = n;

  // Row k of the strictly lower triangle is column k's entries above the diagonal (both
  // triangles are stored).
  const auto above_diagonal = [&](int k, auto&& visit) {
    for (int p = outer[k]; p < outer[k + 1] && inner[p] < k; ++p) visit(inner[p]);
  };

  // Elimination tree and column counts of the factor in one pass (as Eigen's simplicial
  // analysis): row k of L is the union of the tree paths from the columns of row k of A up to k
  // (the row subtree), each node visited once per row; a node reached without a parent yet has k.
  std::vector<int> parent(n, -1), count(n, 1), mark(n, -1);
  for (int k = 0; k < n; ++k) {
    mark[k] = k;
    above_diagonal(k, [&](int i) {
      for (; mark[i] != k; i = parent[i]) {
        if (parent[i] == -1) parent[i] = k;
        ++count[i];
        mark[i] = k;
      }
    });
  }

  // Supernodes: column j continues the supernode of j - 1 when struct(L_{j-1}) = {j - 1} u struct(L_j),
  // which the parent and the counts tell (the structure of a column below its parent is a subset
  // of the parent's).
  std::vector<int> supernode_of(n);
  for (int j = 0; j < n; ++j) {
    if (!(j > 0 && parent[j - 1] == j && count[j - 1] == count[j] + 1)) m_first_column.push_back(j);
    supernode_of[j] = static_cast<int>(m_first_column.size()) - 1;
  }
  const int supernodes = static_cast<int>(m_first_column.size());
  m_first_column.push_back(n);
  m_parent.assign(supernodes, -1);
  m_child_start.assign(supernodes + 1, 0);
  for (int s = 0; s < supernodes; ++s) {
    const int up = parent[m_first_column[s + 1] - 1];
    if (up == -1) continue;
    m_parent[s] = supernode_of[up];
    ++m_child_start[m_parent[s] + 1];
  }
  for (int s = 0; s < supernodes; ++s) m_child_start[s + 1] += m_child_start[s];
  m_children.resize(m_child_start[supernodes]);
  {
    std::vector<int> next(m_child_start.begin(), m_child_start.end() - 1);
    for (int s = 0; s < supernodes; ++s)
      if (m_parent[s] >= 0) m_children[next[m_parent[s]]++] = s;
  }

  // A supernode's rows: its own columns, then the rows of A below them and the rows that its
  // children pass up (every child's rows past its own columns lie in its parent's structure).
  m_row_start.assign(supernodes + 1, 0);
  for (int s = 0; s < supernodes; ++s) m_row_start[s + 1] = m_row_start[s] + count[m_first_column[s]];
  m_rows.resize(m_row_start[supernodes]);
  std::fill(mark.begin(), mark.end(), -1);
  for (int s = 0; s < supernodes; ++s) {
    const int first = m_first_column[s], end = m_first_column[s + 1];
    int* rows = m_rows.data() + m_row_start[s];
    int size = 0;
    for (int j = first; j < end; ++j) rows[size++] = j;
    const auto add = [&](int i) {
      if (i >= end && mark[i] != s) {
        mark[i] = s;
        rows[size++] = i;
      }
    };
    for (int j = first; j < end; ++j)
      for (int p = outer[j]; p < outer[j + 1]; ++p) add(inner[p]);
    for (int q = m_child_start[s]; q < m_child_start[s + 1]; ++q) {
      const int child = m_children[q];
      const int width = m_first_column[child + 1] - m_first_column[child];
      for (int p = m_row_start[child] + width; p < m_row_start[child + 1]; ++p) add(m_rows[p]);
    }
    if (size != count[first]) throw std::logic_error("Supernodal_structure: row structure and column count disagree");
    std::sort(rows + (end - first), rows + size);
  }
  m_column_start.assign(n + 1, 0);
  for (int j = 0; j < n; ++j) m_column_start[j + 1] = m_column_start[j] + count[j];

  // The elimination order: a postorder of the supernodal tree (each child's subtree just before
  // the next child's, all before the parent), so that the updates waiting for their parent form
  // a stack with a parent's children on top. The sizes of the front and of that stack follow.
  m_order.reserve(supernodes);
  std::vector<int> pending;
  for (int root = 0; root < supernodes; ++root) {
    if (m_parent[root] != -1) continue;
    pending.push_back(root);
    std::vector<int>& next_child = mark;  // reused: the next child of a supernode to visit
    next_child[root] = m_child_start[root];
    while (!pending.empty()) {
      const int s = pending.back();
      if (next_child[s] < m_child_start[s + 1]) {
        const int child = m_children[next_child[s]++];
        next_child[child] = m_child_start[child];
        pending.push_back(child);
      } else {
        m_order.push_back(s);
        pending.pop_back();
      }
    }
  }
  std::size_t stack = 0;
  std::vector<std::size_t> stacked(supernodes, 0);  // the size of s's update on the stack
  for (const int s : m_order) {
    const std::size_t rows = m_row_start[s + 1] - m_row_start[s], width = m_first_column[s + 1] - m_first_column[s];
    m_largest_front = std::max(m_largest_front, rows);
    for (int q = m_child_start[s]; q < m_child_start[s + 1]; ++q) stack -= stacked[m_children[q]];
    if (m_parent[s] >= 0) {
      stacked[s] = (rows - width) * (rows - width);
      stack += stacked[s];
      m_largest_stack = std::max(m_largest_stack, stack);
    }
  }
}

template <bool cholesky>
bool Supernodal_structure::factor(const Sparse& symmetric, Sparse* lower, Eigen::VectorXd* pivots) const {
  if (symmetric.rows() != m_size || symmetric.cols() != m_size || !symmetric.isCompressed())
    throw std::invalid_argument("supernodal factorization: the matrix does not have the analysed size or is not compressed");
  const int n = m_size;
  const int supernodes = static_cast<int>(m_parent.size());
  const int* outer = symmetric.outerIndexPtr();
  const int* inner = symmetric.innerIndexPtr();
  const double* values = symmetric.valuePtr();
  if (cholesky) {
    lower->resize(n, n);
    lower->resizeNonZeros(m_column_start[n]);
    std::copy(m_column_start.begin(), m_column_start.end(), lower->outerIndexPtr());
  } else {
    pivots->resize(n);
  }
  // Each front is assembled and eliminated in one buffer, then its update (the lower-right block
  // past its own columns) waits on the stack for its parent: two allocations in all, instead of
  // two per supernode through the allocator the other stages' threads share.
  std::vector<double> front_storage(m_largest_front * m_largest_front);
  std::vector<double> stack(m_largest_stack);
  std::vector<std::size_t> update_position(supernodes, 0);
  std::size_t top = 0;
  std::vector<int> local(n);
  for (const int s : m_order) {
    const int first = m_first_column[s], width = m_first_column[s + 1] - first;
    const int* rows = m_rows.data() + m_row_start[s];
    const int m = m_row_start[s + 1] - m_row_start[s];
    for (int q = 0; q < m; ++q) local[rows[q]] = q;

    // Assembly: the lower triangle of A's columns, then the children's updates (extend-add), in
    // ascending order of the children whatever their place on the stack.
    Eigen::Map<Eigen::MatrixXd> front(front_storage.data(), m, m);
    front.setZero();
    for (int j = 0; j < width; ++j)
      for (int p = outer[first + j]; p < outer[first + j + 1]; ++p)
        if (inner[p] >= first + j) front(local[inner[p]], j) += values[p];
    for (int q = m_child_start[s]; q < m_child_start[s + 1]; ++q) {
      const int child = m_children[q];
      const int child_width = m_first_column[child + 1] - m_first_column[child];
      const int* child_rows = m_rows.data() + m_row_start[child] + child_width;
      const int size = m_row_start[child + 1] - m_row_start[child] - child_width;
      const double* update = stack.data() + update_position[child];
      for (int b = 0; b < size; ++b) {
        double* column = &front(0, local[child_rows[b]]);
        const double* source = update + static_cast<std::size_t>(b) * size;
        for (int a = b; a < size; ++a) column[local[child_rows[a]]] += source[a];
      }
      top = std::min(top, update_position[child]);  // the children's updates are the stack's top
    }

    // Partial elimination of the front's first `width` columns.
    if (width <= narrow_front) {
      for (int j = 0; j < width; ++j) {
        double* column = &front(0, j);
        double pivot = column[j];
        // LL^T scales the column before the update (l l^T), LDL^T after it (w w^T / d).
        if (cholesky) {
          if (!(pivot > 0)) return false;
          pivot = std::sqrt(pivot);
          for (int i = j; i < m; ++i) column[i] /= pivot;
        } else {
          (*pivots)(first + j) = pivot;
          if (pivot == 0) return false;
        }
        for (int c = j + 1; c < m; ++c) {
          const double x = cholesky ? column[c] : column[c] / pivot;
          double* target = &front(0, c);
          for (int i = c; i < m; ++i) target[i] -= x * column[i];
        }
        if (!cholesky)
          for (int i = j + 1; i < m; ++i) column[i] /= pivot;
      }
    } else {
      auto diagonal = front.topLeftCorner(width, width);  // a Map's blocks bind to Ref
      auto below = front.bottomLeftCorner(m - width, width);
      auto update = front.bottomRightCorner(m - width, m - width);
      if (cholesky) {
        Eigen::Ref<Eigen::MatrixXd> in_place(diagonal);
        Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> llt(in_place);
        if (llt.info() != Eigen::Success) return false;
        if (m > width) {
          diagonal.triangularView<Eigen::Lower>().adjoint().solveInPlace<Eigen::OnTheRight>(below);
          update.selfadjointView<Eigen::Lower>().rankUpdate(below, -1.0);
        }
      } else {
        // The diagonal block's own LDL^T, one column at a time (it is small against the rest).
        for (int j = 0; j < width; ++j) {
          const double pivot = front(j, j);
          (*pivots)(first + j) = pivot;
          if (pivot == 0) return false;
          for (int c = j + 1; c < width; ++c)
            front.col(c).segment(c, width - c).noalias() -= (front(c, j) / pivot) * front.col(j).segment(c, width - c);
          front.col(j).segment(j + 1, width - j - 1) /= pivot;
        }
        if (m > width) {
          // below <- W = A21 L11^-T = L21 D; update -= L21 D L21^T = (W D^-1) W^T.
          diagonal.triangularView<Eigen::UnitLower>().adjoint().solveInPlace<Eigen::OnTheRight>(below);
          const Eigen::MatrixXd scaled = below * pivots->segment(first, width).cwiseInverse().asDiagonal();
          update.triangularView<Eigen::Lower>() -= scaled * below.transpose();
        }
      }
    }
    if (cholesky)
      for (int j = 0; j < width; ++j) {
        const int start = m_column_start[first + j];
        std::copy(rows + j, rows + m, lower->innerIndexPtr() + start);
        std::copy(&front(j, j), &front(0, j) + m, lower->valuePtr() + start);
      }
    if (m_parent[s] >= 0) {
      const int size = m - width;
      update_position[s] = top;
      for (int b = 0; b < size; ++b)
        std::copy(&front(width + b, width + b), &front(0, width + b) + m,
                  stack.data() + top + static_cast<std::size_t>(b) * size + b);
      top += static_cast<std::size_t>(size) * size;
    }
  }
  return true;
}

bool supernodal_cholesky(const Sparse& symmetric, const Supernodal_structure& structure, Sparse& lower) {
  return structure.factor<true>(symmetric, &lower, nullptr);
}

bool supernodal_ldlt_pivots(const Sparse& symmetric, const Supernodal_structure& structure, Eigen::VectorXd& pivots) {
  return structure.factor<false>(symmetric, nullptr, &pivots);
}

}  // namespace internal
}  // namespace isomatch
