// Packed databases: what a search needs of a million shapes in one file that is memory-mapped
// rather than read, so that a query touches only the bytes it scans (doc/packed_format.md).
//
// A Descriptor_database (a folder of `.isod` files, 130 KB a shape) is the archive: it keeps
// everything a descriptor holds. A Packed_database keeps only what rank_packed_database() reads:
// the uint16 FV features the prefilter scans, the PSSDs at the 2^-20 resolution the exact BGM
// works at, and the area-scaled eigenvalues (ShapeDNA and the Weyl spectrum of combined), about
// 14.6 KB a shape at r = 100 (14.6 GB for a million).
#ifndef ISOMATCH_PACKED_DATABASE_H
#define ISOMATCH_PACKED_DATABASE_H

#include <isomatch/descriptor_database.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace isomatch {

/// Writes a packed database file, one shape at a time (a million shapes need not be in memory
/// at once), atomically: the content goes to a temporary file next to `path` that finish()
/// renames to `path`; a writer destroyed before finish() (an exception, an interrupted run)
/// removes it, so `path` is never seen half-written.
///
/// Every shape of a packed database has the same number of reference points r and the same
/// settings (those given here).
class Packed_database_writer {
 public:
  /// @param path the file to write
  /// @param parameters the settings every shape was described with
  /// @param references r, the number of reference points of every shape (>= 1)
  /// @param count the number of shapes that will be added (>= 1)
  /// @throws Parameter_error if references or count is 0
  /// @throws Input_error naming the file if the temporary cannot be created or sized
  Packed_database_writer(const std::string& path, const Descriptor_parameters& parameters, std::size_t references,
                         std::size_t count);
  ~Packed_database_writer();
  Packed_database_writer(const Packed_database_writer&) = delete;
  Packed_database_writer& operator=(const Packed_database_writer&) = delete;

  /// Adds a shape: its name, PSSDs, FV feature (fiedler.feature, in its Fiedler order) and
  /// area_scaled_eigenvalues() (so it must store stored_eigenvalues eigenvalues at least).
  /// @throws Parameter_error naming the shape if its parameters or r differ from the writer's, its
  ///         name is not valid (Descriptor_database::is_valid_name()), a value is outside [0, 1],
  ///         or more than `count` shapes are added
  /// @throws Input_error as shape_dna()
  void add(const Shape_descriptor& descriptor);

  /// Adds a shape from its parts, for shapes that are not whole descriptors (the scale
  /// benchmark's perturbed copies).
  /// @param name the shape name
  /// @param pssd r x d PSSDs, entries in [0, 1]
  /// @param feature the FV feature of those PSSDs, r * d values in [0, 1]
  /// @param scaled_eigenvalues area_scaled_eigenvalues() of the shape: min(eigenvalues_stored(),
  ///        weyl_spectrum_eigenvalues) - 1 values of the writer's parameters (20 for the defaults)
  /// @throws Parameter_error as add(const Shape_descriptor&)
  void add(const std::string& name, const Descriptor_matrix& pssd, const Eigen::VectorXd& feature,
           const Eigen::VectorXd& scaled_eigenvalues);

  /// Writes the names and the header, then renames the file to `path`.
  /// @throws Parameter_error if fewer than `count` shapes were added
  /// @throws Input_error naming the file if it cannot be written
  void finish();

 private:
  struct State;
  std::unique_ptr<State> m_state;
};

/// A packed database file, memory-mapped read-only.
///
/// open() checks everything that does not need the data read: the header's checksum, the format
/// version, the sizes and offsets of the sections against each other and against the file size
/// (a truncated or extended file is refused), and the table of names. verify() checks the
/// checksum of all the data, which reads the whole file once (a few seconds for a million shapes).
///
/// Thread safety: immutable after open(); any number of searches may run at once.
class Packed_database {
 public:
  /// Version of the layout written by Packed_database_writer; open() reads it and format 1 (whose
  /// spectrum section holds ShapeDNA's 10 values only, so combined compares 10 there).
  static constexpr std::uint32_t format_version = 2;

  /// Maps a packed database file.
  /// @throws Input_error naming the file if it is missing, not a packed database, of another
  ///         version, truncated, or inconsistent
  static Packed_database open(const std::string& path);

  /// Reads all the data and compares it with the checksum of the header.
  /// @throws Input_error naming the file if they differ (a damaged file)
  void verify() const;

  /// @{
  /// Movable, not copyable (it owns the mapping).
  Packed_database(Packed_database&&) noexcept;
  Packed_database& operator=(Packed_database&&) noexcept;
  /// @}
  ~Packed_database();

  const std::string& path() const;                  ///< the file
  const Descriptor_parameters& parameters() const;  ///< the parameters of every descriptor in it
  /// Number of shapes.
  std::size_t size() const;
  /// r, the number of reference points of every shape.
  std::size_t references() const;
  /// d, the length of one PSSD.
  std::size_t block_size() const;
  /// Bytes mapped (the whole file).
  std::size_t mapped_bytes() const;

  /// Name of shape k.
  std::string name(std::size_t k) const;
  /// The PSSDs of shape k at the resolution of the exact BGM (multiples of 2^-20), r x d.
  Descriptor_matrix pssd(std::size_t k) const;
  /// area_scaled_eigenvalues() of shape k as stored (10 to 20 values, the same for every shape).
  Eigen::VectorXd area_scaled_eigenvalues(std::size_t k) const;
  /// The ShapeDNA of shape k (the first 10 of area_scaled_eigenvalues()).
  Eigen::VectorXd shape_dna(std::size_t k) const;
  /// weyl_spectrum() of shape k.
  Eigen::VectorXd weyl_spectrum(std::size_t k) const;
  /// The uint16 FV features of all shapes, for fiedler_scan().
  Fiedler_rows_view fiedler_rows() const;

 private:
  struct State;
  explicit Packed_database(std::unique_ptr<State> state);
  std::unique_ptr<State> m_state;
};

/// The PSSDs of a descriptor at the resolution of the exact BGM: each entry rounded to the
/// nearest multiple of 2^-20 (ties to even), as bipartite_matching_dissimilarity() rounds them,
/// so BGM gives the same value, to the bit, on the rounded and on the original PSSDs.
/// @throws Parameter_error if an entry is outside [0, 1] or NaN
Descriptor_matrix quantized_pssd(const Descriptor_matrix& pssd);

/// Time spent in the two stages of the last search (for the scale benchmark; not reproducible).
struct Search_timings {
  double prefilter = 0;  ///< seconds of the prefilter scan and of the choice of the candidates
  double exact = 0;      ///< seconds of the exact stage
};

/// rank_database() on a packed database: the same search (Search_options) on the same numbers.
///  - bgm, combined, two-stage: the prefilter scans the uint16 FV features of the file and
///    combines them with the stored Weyl spectra (the values of the in-memory two-stage search, so
///    the same candidates), the exact stage computes BGM on
///    the stored PSSDs: the dissimilarities of rank_database() to the bit, and (exhaustive or with
///    candidates >= size()) the same ranking.
///  - bgm, combined, exhaustive: the method on every shape (about 190 us a shape at r = 100).
///  - fv: the uint16 scan of the file, whatever the options (the in-memory exhaustive FV scans
///    float32 copies: the values differ by at most L / 65535, see Feature_storage::uint16).
///  - shapedna: the Euclidean distance of the stored vectors, whatever the options.
///  - sorted: refused (the file stores no sorted features; a Descriptor_database scans them).
///
/// @param query the query's descriptor, made with the database's parameters and r
/// @param database the packed database
/// @param method the matching
/// @param search exhaustive or two-stage, and the number of candidates
/// @param threads number of threads; 0 = all hardware threads; the result does not depend on it
/// @param timings if not null, receives the seconds of the two stages
/// @return as rank_database() with Search_options, indices into the packed database
/// @throws Input_error naming the file if the query was made with other parameters or another r
/// @throws Parameter_error if search.candidates is 0 or the method is sorted
std::vector<Ranked_shape> rank_packed_database(const Shape_descriptor& query, const Packed_database& database,
                                               Matching_method method, const Search_options& search,
                                               unsigned threads = 1, Search_timings* timings = nullptr);

}  // namespace isomatch

#endif  // ISOMATCH_PACKED_DATABASE_H
