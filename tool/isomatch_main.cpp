// isomatch <command> [options] <files>: the command-line face of the library.
#include "commands.h"

#include <isomatch/exceptions.h>

#include <cstring>
#include <iostream>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace {

using isomatch::tool::Command;

const Command commands[] = {
    {"info", isomatch::tool::run_info, "info MESH [--all-components] [--strict] [--json]: size, topology, what validation changed"},
    {"spectrum", isomatch::tool::run_spectrum,
     "spectrum MESH [--k N] [--lumped] [--all-components] [--strict] [--json]: Laplace-Beltrami eigenvalues"},
    {"critical", isomatch::tool::run_critical,
     "critical MESH [--eigenfunctions 2-5] [--function FILE] [--epsilon E] "
     "[--critical-point-simplification persistence|paper_epsilon|none] "
     "[--json]: critical points of eigenfunctions or of a per-vertex field"},
    {"geodesic", isomatch::tool::run_geodesic,
     "geodesic MESH --from V [--to V ...] [-o FILE] [eSIG options: --esig-*, --random-seed] [--json]: eSIG "
     "geodesic distances from mesh vertex V"},
    {"describe", isomatch::tool::run_describe,
     "describe MESH -o FILE.isod [--compact] [--strict] [descriptor options] [--json]: extract the shape descriptor; --compact writes the compact .isod layout (what "
     "matching reads, about 21 kB instead of 149 kB at r = 100; doc/isod_format.md)"},
    {"export", isomatch::tool::run_export,
     "export MESH -o OUT.ply [--colour voronoi|eigenfunction|critical] [descriptor options]: PLY of every stage for "
     "MeshLab/ParaView, samples in OUT_samples.ply"},
    {"index", isomatch::tool::run_index,
     "index MESH|FOLDER|@LIST... -o DB_DIR [--compact] [--jobs N] [--shard I/N] [descriptor options] [--json]: describe many "
     "meshes in parallel into a database (resumes: up-to-date descriptors are kept; failing meshes are listed, exit "
     "code 1); --shard I/N describes only the meshes at positions I, I+N, I+2N, ... (0-based) of the input list, I in "
     "0..N-1; --compact makes a database of compact .isod files (as describe --compact)"},
    {"merge", isomatch::tool::run_merge,
     "merge DB_DIR... -o DB_DIR [--json]: one database from several made with the same parameters (shards of "
     "index --shard), files copied byte for byte; refuses other parameters or different descriptors of one name"},
    {"match", isomatch::tool::run_match,
     "match A B [--method bgm|fv|sorted|shapedna|combined] [--correspondence FILE] [descriptor options] [--json]: dissimilarity of two meshes "
     "or .isod files (seconds: the matching only, not the extraction); FILE gets the BGM pairs as CSV "
     "reference_a,reference_b,cost,ax,ay,az,bx,by,bz (PSSD rows, their L1 cost, the two reference points)"},
    {"query", isomatch::tool::run_query,
     "query DB_DIR MESH|ISOD [--method bgm|fv|sorted|shapedna|combined] [--top N] [--candidates K | --exact] [--jobs N] "
     "[--json]: database shapes ranked by dissimilarity (a mesh is described with the database's settings); bgm and "
     "combined search in two stages by default: the K shapes nearest by FV times the Weyl spectrum (default K = 1000) ranked by their exact "
     "dissimilarity; --exact ranks every shape (fv, sorted and shapedna always do)"},
    {"distances", isomatch::tool::run_distances,
     "distances DB_DIR -o MATRIX.csv [--method bgm|fv|sorted|shapedna|combined] [--jobs N] [--json]: all-pairs dissimilarity matrix"},
    {"evaluate", isomatch::tool::run_evaluate,
     "evaluate MATRIX.csv --classes CLASSES.csv [--column fine|coarse|NAME] [--json]: NN, FT, ST, E, DCG, mAP, P50, "
     "P100 and the precision-recall curve (default column: the first)"},
};

void print_usage(std::ostream& out) {
  out << "usage: isomatch <command> [options] <files>\n\ncommands:\n";
  for (const Command& c : commands) out << "  " << c.synopsis << "\n";
  out << "\ndescriptor options (describe, export, index, match; the manifest's names in parentheses, with the "
         "defaults):\n"
      << isomatch::tool::descriptor_options_help();
  out << "\nexit codes: 0 success, 1 bad input file, 2 usage error, 3 solver failure, 4 internal error\n";
}


}  // namespace

int main(int argc, char** argv) {
  using namespace isomatch::tool;
#if defined(__GLIBC__)
  // Huge pages for the heap are asked for by bin/isomatch (tool/launcher), which starts this
  // program with the tunable that glibc reads only at start.
  // A mesh's matrices, factors and bases (megabytes to tens of megabytes each) are allocated and
  // freed several times per mesh. By default glibc gives every such block back to the kernel when
  // it is freed, and the next one page-faults afresh: that was 15 % of `spectrum michael0 --k 11`
  // and 10 % of `describe michael0`. Freed blocks up to 32 MB (glibc's largest threshold; the
  // Krylov basis is 30 MB) now stay in the heap for the next one, at the same peak memory within
  // 1 MB for describe (doc/results.md).
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  // One heap for all threads. describe runs the spectrum on a TBB worker thread, which glibc gave
  // an arena of its own: that arena had no huge pages (only the main heap gets them), and each
  // arena kept its own freed blocks. With one arena describe michael0 took 13 % less time and
  // 1-3 MB less memory, `index` TOSCA --jobs 2 30 MB less (223-234 -> 194 MB) at 26.0 -> 26.6 s.
  mallopt(M_ARENA_MAX, 1);
#endif
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") || !std::strcmp(argv[1], "help")) {
    print_usage(argc < 2 ? std::cerr : std::cout);
    return argc < 2 ? exit_usage_error : exit_success;
  }
  for (const Command& command : commands) {
    if (std::strcmp(argv[1], command.name) != 0) continue;
    try {
      return command.run(argc - 1, argv + 1);
    } catch (const Usage_error& e) {
      std::cerr << "isomatch " << command.name << ": " << e.what() << "\nusage: isomatch " << command.synopsis << "\n";
      return exit_usage_error;
    } catch (const isomatch::Parameter_error& e) {
      std::cerr << "isomatch " << command.name << ": " << e.what() << "\n";
      return exit_usage_error;
    } catch (const isomatch::Solver_error& e) {
      std::cerr << "isomatch " << command.name << ": " << e.what() << "\n";
      return exit_solver_error;
    } catch (const isomatch::Input_error& e) {
      std::cerr << "isomatch " << command.name << ": " << e.what() << "\n";
      return exit_input_error;
    } catch (const std::bad_alloc&) {
      std::cerr << "isomatch " << command.name << ": out of memory\n";
      return exit_internal_error;
    } catch (const std::exception& e) {
      std::cerr << "isomatch " << command.name << ": internal error: " << e.what() << "\n";
      return exit_internal_error;
    }
  }
  std::cerr << "isomatch: unknown command '" << argv[1] << "'\n";
  print_usage(std::cerr);
  return exit_usage_error;
}
