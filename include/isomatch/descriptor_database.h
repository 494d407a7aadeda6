// Descriptor databases and the dissimilarities between shape descriptors (paper Sect. 4.2).
//
// A database is a folder holding one `<name>.isod` file per shape (see write_descriptor()) and a
// manifest, `isomatch_database.txt`, that records the database format version, the `.isod`
// format version and Descriptor_parameters::to_string() of the settings every descriptor of the
// folder was made with. Descriptors are comparable only when made with equal settings, so a
// database refuses a descriptor made with others.
//
// With the two matchings of matching.h (BGM and FV), the spectrum (ShapeDNA) and BGM and
// ShapeDNA combined, this header compares whole shape descriptors: one pair (dissimilarity()), a query against a database (rank_database()) and
// all pairs of a database (dissimilarity_matrix()), the last two in parallel and with results
// that do not depend on the number of threads.
#ifndef ISOMATCH_DESCRIPTOR_DATABASE_H
#define ISOMATCH_DESCRIPTOR_DATABASE_H

#include <isomatch/descriptors.h>
#include <isomatch/matching.h>

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace isomatch {

// ---------------------------------------------------------------------------------------------
// Descriptor databases
// ---------------------------------------------------------------------------------------------

/// A folder of `.isod` descriptor files made with one set of Descriptor_parameters.
///
/// Layout: `<folder>/isomatch_database.txt` (the manifest, a text file) and
/// `<folder>/<name>.isod` for each shape, `<name>` being the shape name stored in the file.
/// The manifest reads
/// \code
/// # isomatch descriptor database ...
/// format 1
/// isod_format 4
/// parameters number_of_eigenfunctions=5 lumped_mass=0 ... number_of_reference_points=100
/// \endcode
/// `isod_format` is the Isod_version of every `.isod` file of the database: 4 (full) or 5
/// (compact, for large collections). Other files in the folder are ignored. Every file is written atomically
/// (internal::write_file_atomically), so an interrupted run leaves complete descriptors only,
/// and a later run can resume (contains_up_to_date()).
///
/// Thread safety: the object is immutable after open()/create(); add() may be called from
/// several threads at once for different names, concurrently with load() of other names.
class Descriptor_database {
 public:
  /// Version of the manifest layout written by create() and the only one open() accepts.
  static constexpr std::uint32_t format_version = 1;
  /// File name of the manifest inside the folder.
  static const char* const manifest_name;

  /// Opens an existing database.
  /// @param folder the database folder
  /// @return the database, its parameters read from the manifest
  /// @throws Input_error naming the folder if it or its manifest is missing, the manifest is of
  ///         another format version or `.isod` version (2 and 3 are read), or its parameters line is not the
  ///         to_string() of a Descriptor_parameters (e.g. written by another isomatch version)
  static Descriptor_database open(const std::string& folder);

  /// Opens the database in `folder` if there is one, otherwise creates it (the folder and its
  /// parents as needed, then the manifest).
  /// @param folder the database folder; it may exist (empty or holding other files than .isod)
  /// @param parameters the settings of the descriptors it will hold
  /// @param isod_version the layout its `.isod` files are written in
  /// @return the database
  /// @throws Parameter_error naming both settings if the folder holds a database made with
  ///         other parameters or another Isod_version
  /// @throws Input_error if the folder cannot be created or written, is a file, holds `.isod`
  ///         files but no manifest (a folder that is not a database is never adopted), or its
  ///         manifest cannot be read (see open())
  static Descriptor_database create(const std::string& folder, const Descriptor_parameters& parameters,
                                    Isod_version isod_version = Isod_version::full);

  /// The folder, as given to open()/create().
  const std::string& folder() const { return m_folder; }
  /// The settings of every descriptor of the database.
  const Descriptor_parameters& parameters() const { return m_parameters; }
  /// The layout of every `.isod` file of the database.
  Isod_version isod_version() const { return m_isod_version; }

  /// Names of the shapes whose `.isod` file is in the folder, sorted (byte order).
  std::vector<std::string> names() const;
  /// Whether `<folder>/<name>.isod` exists (it is not read).
  bool contains(const std::string& name) const;
  /// `<folder>/<name>.isod`.
  std::string path(const std::string& name) const;

  /// Reads the descriptor of `name`.
  /// @throws Input_error if the file is missing or corrupted (see read_descriptor()), holds
  ///         another shape's name, was made with other parameters than the manifest's, or is
  ///         of another Isod_version
  Shape_descriptor load(const std::string& name) const;
  /// Reads every descriptor, in the order of names().
  /// @throws Input_error as load()
  std::vector<Shape_descriptor> load_all() const;

  /// Writes `descriptor` as `<folder>/<descriptor.name>.isod` in the database's Isod_version,
  /// atomically, replacing an existing file of that name.
  /// @throws Parameter_error naming both settings if descriptor.parameters differ from the
  ///         database's
  /// @throws Input_error if the name is not a valid shape name (see is_valid_name()) or the
  ///         file cannot be written
  void add(const Shape_descriptor& descriptor) const;

  /// Whether the stored descriptor of `name` can be kept instead of being recomputed from
  /// `source_mesh_path`: the `.isod` file exists, was last modified strictly after the mesh
  /// file, and reads back (load() succeeds: same name, same parameters, not corrupted). A
  /// missing mesh file gives false. Equal modification times give false: on a file system with
  /// coarse timestamps, a mesh edited within the same tick as the descriptor must not be missed.
  bool contains_up_to_date(const std::string& name, const std::string& source_mesh_path) const;

  /// Shape names must be usable as file names on every system: non-empty, at most 200 bytes,
  /// no '/', '\\', control characters or NUL, and not "." or "..".
  static bool is_valid_name(const std::string& name);

 private:
  Descriptor_database(std::string folder, Descriptor_parameters parameters, Isod_version isod_version)
      : m_folder(std::move(folder)), m_parameters(parameters), m_isod_version(isod_version) {}

  std::string m_folder;
  Descriptor_parameters m_parameters;
  Isod_version m_isod_version;
};

/// What index_meshes() did with one mesh file.
struct Indexed_mesh {
  /// Described and added; up to date already and kept; not read or not described.
  enum class Outcome { indexed, kept, failed };
  std::string path;                  ///< the mesh file
  std::string name;                  ///< the shape name, its descriptor's
  Outcome outcome = Outcome::failed; ///< what became of it
  std::string error;                 ///< failed: why, starting with the path
  std::vector<std::string> repairs;  ///< indexed: what validation repaired (Mesh_report::changes)
  double seconds = 0;                ///< indexed or failed: reading and describing the mesh
};

/// Settings of index_meshes().
struct Index_options {
  unsigned threads = 0;  ///< meshes described at once (0: all cores, see set_thread_limit())
  bool strict = false;   ///< refuse meshes with repairable defects (read_mesh()'s `strict`)
  /// Called once, before any mesh is described, with the number of descriptors kept and of
  /// meshes to describe (e.g. to size a progress bar).
  std::function<void(std::size_t kept, std::size_t to_describe)> on_start;
  /// Called as each described mesh finishes (from the worker threads, one call at a time), e.g.
  /// for a progress bar; not for the meshes kept.
  std::function<void(const Indexed_mesh&)> on_done;
};

/// Describes mesh files into a database with its parameters and layout, resuming an earlier
/// run: a shape whose descriptor is up to date (Descriptor_database::contains_up_to_date()) is
/// kept, every other one read (read_mesh(), repairs reported), described and added, each thread
/// taking whole meshes. A mesh that cannot be read or described is reported as failed, not
/// thrown, so that one bad file does not stop a collection.
/// @param database the database (its parameters and layout are used)
/// @param paths the mesh files
/// @param names their shape names (the same count; mesh_name_from_path() is the usual choice)
/// @param options threads, strict reading, progress callbacks
/// @return one entry per path, in the order of `paths`
/// @throws Parameter_error if `names` and `paths` differ in size or a name is not
///         Descriptor_database::is_valid_name()
std::vector<Indexed_mesh> index_meshes(const Descriptor_database& database, const std::vector<std::string>& paths,
                                       const std::vector<std::string>& names, const Index_options& options = {});

/// What merge_descriptor_databases() did.
struct Database_merge_summary {
  std::size_t copied = 0;           ///< descriptors written into the output
  std::size_t already_present = 0;  ///< descriptors the output held already, identical
};

/// Merges descriptor databases made with equal parameters (e.g. the shards of
/// `isomatch index --shard i/n`) into one: the union of their descriptors, each `.isod` file
/// copied byte for byte, so the merged database equals the one a single run would have made.
///
/// Everything is checked before anything is written: every input is opened and every
/// descriptor read back (Descriptor_database::load()); a shape name found in several inputs (or
/// already in the output) must have identical files there.
/// @param inputs the database folders (at least one); `output` may be one of them
/// @param output the merged database: created (see Descriptor_database::create()) or, if it
///        exists, completed
/// @return how many descriptors were copied and how many were there already
/// @throws Parameter_error naming both folders and both settings if an input, or an existing
///         output, was made with other parameters than the first input
/// @throws Input_error if an input is not a database, a descriptor is damaged, a shape name has
///         different descriptors in two databases, or the output cannot be written
Database_merge_summary merge_descriptor_databases(const std::vector<std::string>& inputs, const std::string& output);

// ---------------------------------------------------------------------------------------------
// Dissimilarities between shape descriptors
// ---------------------------------------------------------------------------------------------

/// The ways of comparing two shape descriptors: the two matchings of Sect. 4.2, the spectrum
/// alone, and the two combined.
enum class Matching_method {
  bipartite,  ///< BGM: delta*, a minimum-weight perfect matching of the PSSDs (the paper's OurBGM)
  fiedler,    ///< FV: L1 distance of the Fiedler-ordered feature vectors (the paper's OurFV)
  sorted,     ///< L1 distance of the sorted PSSD columns (beyond the paper): sorted_pssd_dissimilarity()
  shape_dna,  ///< ShapeDNA: Euclidean distance of the area-scaled eigenvalues (the benchmark's Reuter06)
  combined    ///< the geometric mean of BGM (per reference point) and the Weyl-normalized spectrum: combined_dissimilarity()
};

/// "bgm", "fv", "sorted", "shapedna" or "combined": the names of the command-line tool, of the
/// JSON reports and of the Python module.
const char* matching_method_name(Matching_method method);

/// The method called `name` (one of the names of matching_method_name()).
/// @throws Parameter_error for any other name
Matching_method parse_matching_method(const std::string& name);

/// ShapeDNA of a descriptor: its eigenvalues lambda_2..lambda_11 times its area (shape_dna() of
/// baselines.h on the stored spectrum, see stored_eigenvalues).
/// @throws Input_error naming the shape if it stores fewer than stored_eigenvalues eigenvalues
///         (a mesh of fewer than 11 vertices, or a descriptor written before they were stored)
Eigen::VectorXd shape_dna(const Shape_descriptor& descriptor);

/// Eigenvalues, counting lambda_1 = 0, that the spectral term of Matching_method::combined reads
/// at most: the 21 that a descriptor with the default diffusion distance stores
/// (distance_eigenfunctions).
constexpr int weyl_spectrum_eigenvalues = 21;

/// The non-zero eigenvalues a descriptor stores, up to weyl_spectrum_eigenvalues - 1 of them,
/// times its area: lambda_2 A .. lambda_{m+1} A with m = min(stored, weyl_spectrum_eigenvalues) - 1
/// (20 for the default descriptors, 10 for those of the geodesic distance, which store
/// stored_eigenvalues). The first 10 are shape_dna(), to the bit.
/// @throws Input_error as shape_dna()
Eigen::VectorXd area_scaled_eigenvalues(const Shape_descriptor& descriptor);

/// The Weyl-normalized spectrum, the spectral term of Matching_method::combined: entry j - 1 is
/// lambda_{j+1} A / (4 pi j), j = 1..m, of area_scaled_eigenvalues() `scaled`. By Weyl's law
/// lambda_{j+1} A tends to 4 pi j on every surface, so every entry is about 1 and a relative change
/// of any eigenvalue counts the same in the Euclidean distance; in ShapeDNA's raw values the
/// largest eigenvalues dominate it. (doc/design.md §3.14: chosen on the synthetic databases.)
Eigen::VectorXd weyl_spectrum(const Eigen::Ref<const Eigen::VectorXd>& scaled);

/// weyl_spectrum() of area_scaled_eigenvalues(descriptor).
/// @throws Input_error as shape_dna()
Eigen::VectorXd weyl_spectrum(const Shape_descriptor& descriptor);

/// Euclidean distance of two weyl_spectrum() vectors over the entries both have (all 20 when both
/// descriptors have the default settings).
double weyl_spectrum_distance(const Eigen::VectorXd& a, const Eigen::VectorXd& b);

/// Shapes with different numbers of reference points.
///
/// A shape whose sample set Q was smaller than the r asked for has r' = |Q| < r reference
/// points. Two shapes with r_a != r_b are compared as if both had been described with
/// r = min(r_a, r_b): the first r reference points of the larger set, in sampling order. This is
/// exactly the descriptor that r references would have given, because a PSSD depends on the
/// whole of Q but not on r (Sect. 4.1), and the Fiedler order is recomputed on those r points.
/// Sorted features, the distributions over all of Q at r_a and r_b levels, are compared at
/// min(r_a, r_b) levels (coarser_sorted_pssd_feature()). The result, a sum over r pairs (BGM), r
/// blocks (FV) or r levels (sorted), is then multiplied by
/// max(r_a, r_b) / min(r_a, r_b), the mean cost of a pair times the larger r, so that it is on
/// the scale of the comparisons between full-sized shapes; without this a shape with few
/// references would look close to every other. With r_a = r_b (the usual case) nothing of this
/// applies and the values are exactly those of Sect. 4.2.

/// BGM of two shape descriptors: bipartite_matching_dissimilarity() of their PSSD matrices with
/// the L1 metric, i.e. delta*(V_a, V_b) of Sect. 4.2 and the correspondence pi*.
///
/// @param a, b descriptors made with equal parameters; for different numbers of reference
///        points see "Shapes with different numbers of reference points" above
/// @return the dissimilarity and pi*: reference point i of `a` (row i of a.pssd, sample i of
///         a.samples) is matched to reference point correspondence[i] of `b`, for
///         i < min(r_a, r_b)
/// @throws Input_error naming both shapes and both settings if their parameters differ
Bipartite_matching bipartite_matching_dissimilarity(const Shape_descriptor& a, const Shape_descriptor& b);

/// The combined dissimilarity of a pair of shapes from its two terms: their geometric mean
///   sqrt(bipartite / references * spectrum).
/// The PSSD matching sees the distribution of intrinsic distances, which local stretch and
/// topological changes of a pose disturb; the spectrum integrates over the whole surface and is
/// blind to what the PSSDs see (isospectral but different shapes). A product ranks a pair by the
/// relative change of each term, so neither term needs a unit or a weight: no number of this
/// method was fitted to any data set (see doc/design.md, §3.14, for the measured alternatives).
/// A pure function of the pair, so match, query and distances agree and adding shapes to a
/// database changes no value. It is 0 when either term is, i.e. for two shapes with the same
/// PSSDs or the same eigenvalues (to the last bit: in practice a shape and its scaled copy).
/// @param bipartite delta* of bipartite_matching_dissimilarity(const Shape_descriptor&, const Shape_descriptor&)
/// @param references max(r_a, r_b), the number of pairs delta* is on the scale of (delta* / r is
///        the mean L1 cost of a matched pair, which keeps the value independent of r)
/// @param spectrum weyl_spectrum_distance() of the two weyl_spectrum() vectors
double combined_dissimilarity(double bipartite, std::size_t references, double spectrum);

/// Dissimilarity of two shapes by one of the methods:
///  - Matching_method::bipartite: bipartite_matching_dissimilarity(a, b).dissimilarity;
///  - Matching_method::fiedler: fiedler_dissimilarity(a.fiedler, b.fiedler), in double precision
///    (dissimilarity_matrix() and rank_database() scan single-precision copies instead; the
///    values differ by about 1e-5 relative, see Feature_storage::float32).
///  - Matching_method::sorted: sorted_pssd_dissimilarity() of a.sorted_feature and
///    b.sorted_feature, in double precision (dissimilarity_matrix() and rank_database() scan
///    single-precision copies instead, as for FV); a descriptor read from a `.isod` file of
///    format version 3 or older has none: a pair with such a descriptor is compared by both
///    shapes' reference points' PSSDs sorted, as those versions did;
///  - Matching_method::shape_dna: the Euclidean distance of shape_dna(a) and shape_dna(b);
///  - Matching_method::combined: combined_dissimilarity() of BGM and weyl_spectrum_distance().
/// Different numbers of reference points: see above.
///
/// @param a, b descriptors made with equal parameters
/// @param method the matching
/// @return delta >= 0 (0 for a shape against itself); symmetric in a and b up to rounding
/// @throws Input_error naming both shapes and both settings if their parameters differ, or
///         (shape_dna, combined) naming a shape that stores too few eigenvalues
double dissimilarity(const Shape_descriptor& a, const Shape_descriptor& b, Matching_method method);

/// The n x n dissimilarity matrix of a set of shapes: entry (i, j) = the dissimilarity of
/// descriptors[i] and descriptors[j].
///
/// The matrix is exactly symmetric with a zero diagonal: each unordered pair {i, j} is computed
/// once, as (i, j) with i < j, and mirrored.
///  - BGM, ShapeDNA, combined: dissimilarity(descriptors[i], descriptors[j], method) for every
///    pair (n (n - 1) / 2 assignment problems for BGM and combined), the rows shared among the
///    threads.
///  - FV: the features of the shapes with equal numbers of reference points are put once in a
///    Fiedler_database (Feature_storage::float32) and row i is fiedler_scan() of
///    descriptors[i].fiedler against the shapes after i in it, so the entries differ from dissimilarity() by at most
///    the float32 tolerance of Feature_storage. Pairs with different numbers of reference points
///    (see above) are computed as by dissimilarity(), in double precision.
///  - sorted: the same with the stored sorted features, a Sorted_feature_database (float32) per
///    number of reference points and sorted_pssd_scan(); pairs of different sizes, or with a
///    descriptor without a stored feature, as by dissimilarity().
/// Each entry is computed by the same code from the same data whatever the number of threads,
/// so the matrix is the same, to the bit, for every value of `threads`.
///
/// @param descriptors the shapes, made with equal parameters (n >= 0; an empty set gives an
///        empty matrix)
/// @param method the matching
/// @param threads number of threads; 0 = all hardware threads; default 1
/// @return the n x n matrix, in the order of `descriptors`
/// @throws Input_error naming the first shape whose parameters differ from those of
///         descriptors[0]
Eigen::MatrixXd dissimilarity_matrix(const std::vector<Shape_descriptor>& descriptors, Matching_method method,
                                     unsigned threads = 1);

/// One result of rank_database().
struct Ranked_shape {
  std::string name;          ///< Shape_descriptor::name of the database shape
  double dissimilarity = 0;  ///< its dissimilarity to the query
  std::size_t index = 0;     ///< its position in the database vector
};

/// The shapes of a database ranked by dissimilarity to a query, by the exhaustive scan (the
/// overload with Search_options searches in two stages by default): ascending dissimilarity, ties
/// by increasing position in `database` (so the ranking is deterministic). A database shape
/// equal to the query (e.g. the query's own descriptor) is not removed: it comes first, at 0.
///  - BGM, ShapeDNA, combined: dissimilarity(query, database[k], method) for every k.
///  - FV: fiedler_scan() of the query against a Fiedler_database (float32) of the database
///    shapes with the query's number of reference points; the others as by dissimilarity().
///    For a query of the database, entries (i, j) with j > i of dissimilarity_matrix() are the
///    same numbers; the mirrored ones (j < i) come from the scan of j and agree within the float32
///    tolerance.
///  - sorted: the same with sorted_pssd_scan() of the stored sorted features (a
///    Sorted_feature_database, float32) of the shapes with the query's number of reference points,
///    when the query and they have one; the others as by dissimilarity().
///
/// @param query the query's descriptor
/// @param database the database shapes, made with the query's parameters
/// @param method the matching
/// @param threads number of threads; 0 = all hardware threads; default 1; the result does not
///        depend on it
/// @return database.size() entries, best first
/// @throws Input_error naming the first database shape whose parameters differ from the
///         query's
std::vector<Ranked_shape> rank_database(const Shape_descriptor& query, const std::vector<Shape_descriptor>& database,
                                        Matching_method method, unsigned threads = 1);

/// How rank_database() (and rank_packed_database()) search: the exhaustive scan, or a two-stage
/// search that ranks only the shapes a cheap prefilter finds nearest.
///
/// Two-stage search, for Matching_method::bipartite and Matching_method::combined (the methods
/// that solve an assignment problem per shape, about 190 us at r = 100):
///  1. prefilter: the FV dissimilarity of the query to every database shape (fiedler_scan() of
///     uint16 features, about 0.3 us a shape), and combined_dissimilarity() of that FV value and
///     weyl_spectrum_distance() (for bgm, FV alone when a shape or the query stores fewer than
///     stored_eigenvalues eigenvalues: descriptors of an older isomatch); the `candidates` shapes
///     of smallest prefilter value (ties by position) are kept;
///  2. exact stage: the method's own dissimilarity() to each candidate, and the candidates
///     ranked by it.
/// What is exact: every dissimilarity returned is the method's exact value (the number the
/// exhaustive scan gives for that shape, to the bit), and the candidates are ranked by it. What
/// is approximate: which shapes are ranked. A shape the prefilter does not keep is missing from
/// the result, and if it would have ranked among the first ones, a later shape takes its place.
/// The default of `candidates` was chosen by measurement (doc/results.md, "Queries at scale"):
/// TOSCA queries against a million perturbed TOSCA shapes find the exhaustive first 10 (recall
/// 1.000), and databases of up to 1,000 shapes are searched exhaustively. Where a database holds
/// many shapes nearly equidistant from the query and no near copy of it, two-stage bgm misses
/// part of BGM's exact first 10 (recall 0.75 among 100,000 perturbed shapes, 0.08 among a
/// million, the shapes returned 0.5% and 5% farther); combined does not (1.000).
/// Matching_method::fiedler, Matching_method::sorted and Matching_method::shape_dna are themselves cheap scans: they are
/// always searched exhaustively, whatever these options.
struct Search_options {
  /// The default number of candidates of the two-stage search.
  static constexpr std::size_t default_candidates = 1000;
  /// true: the exhaustive scan, the method's dissimilarity to every shape; false (the default):
  /// the two-stage search for bgm and combined.
  bool exact = false;
  /// K, the number of shapes the exact stage ranks (>= 1). With K >= the database size the
  /// two-stage search is the exhaustive scan, to the bit.
  std::size_t candidates = default_candidates;
};

/// Whether `options` make rank_database() run the two-stage search for `method` on a database of
/// `size` shapes: not exact, a method with an exact stage (bgm, combined), and fewer candidates
/// than shapes. What `isomatch query` reports as its "search".
bool is_two_stage_search(Matching_method method, const Search_options& options, std::size_t size);

/// The shapes of a database ranked by dissimilarity to a query, searched as `search` says
/// (see Search_options): the exhaustive ranking of rank_database(query, database, method,
/// threads) when the search is exhaustive, otherwise the `search.candidates` shapes the prefilter
/// keeps, ranked by their exact dissimilarity (ascending, ties by position in `database`).
///
/// @param query the query's descriptor
/// @param database the database shapes, made with the query's parameters
/// @param method the matching
/// @param search exhaustive or two-stage, and the number of candidates
/// @param threads number of threads; 0 = all hardware threads; the result does not depend on it
/// @return database.size() entries (exhaustive) or min(candidates, database.size()) (two-stage),
///         best first
/// @throws Parameter_error if search.candidates is 0
/// @throws Input_error as rank_database(), and (combined) naming a shape that stores too few
///         eigenvalues
std::vector<Ranked_shape> rank_database(const Shape_descriptor& query, const std::vector<Shape_descriptor>& database,
                                        Matching_method method, const Search_options& search, unsigned threads = 1);

/// The candidates of a two-stage search from prefilter values: the positions of the `count`
/// smallest values, ties by position, in that order (a partial sort: O(n log count)).
std::vector<std::size_t> smallest_positions(const std::vector<double>& values, std::size_t count);

}  // namespace isomatch

#endif  // ISOMATCH_DESCRIPTOR_DATABASE_H
