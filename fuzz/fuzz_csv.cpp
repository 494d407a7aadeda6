// libFuzzer target for the CSV readers: every input is read both as a dissimilarity matrix
// (read_dissimilarity_csv) and as a classification (read_classification_csv); the two share
// the CSV layer (internal/csv.h) and a file is usually one or the other.
//
// Beyond "no crash, only isomatch::Error": an accepted matrix written back with
// write_dissimilarity_csv reads back to the same names and the same doubles, bit for bit (unless
// the writer refuses a name it cannot represent, with an Input_error); an accepted
// classification gives, for its own shapes, the labels of each of its columns.
#include "fuzz_support.h"

#include <isomatch/retrieval_evaluation.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void check_dissimilarity_round_trip(const isomatch::Dissimilarity_table& table) {
  const std::string copy = isomatch::fuzz::input_path("_copy.csv");
  if (!isomatch::fuzz::reader_accepts("write_dissimilarity_csv", [&] { isomatch::write_dissimilarity_csv(copy, table); }))
    return;
  isomatch::Dissimilarity_table again;
  const bool reread = isomatch::fuzz::reader_accepts("read_dissimilarity_csv", [&] {
    again = isomatch::read_dissimilarity_csv(copy);
  });
  ISOMATCH_FUZZ_CHECK(reread, "a written dissimilarity matrix reads back");
  ISOMATCH_FUZZ_CHECK(again.names == table.names, "same names after a round trip");
  ISOMATCH_FUZZ_CHECK(again.values.rows() == table.values.rows() && again.values.cols() == table.values.cols(),
                      "same size after a round trip");
  for (Eigen::Index i = 0; i < table.values.size(); ++i)
    ISOMATCH_FUZZ_CHECK(same_bits(again.values.data()[i], table.values.data()[i]),
                        "same value after a round trip at " + std::to_string(i));
}

void check_classification(const isomatch::Classification& classification) {
  ISOMATCH_FUZZ_CHECK(classification.labels.size() == classification.column_names.size(), "one label list per column");
  for (std::size_t c = 0; c < classification.column_names.size(); ++c) {
    std::vector<std::string> labels;
    const bool found = isomatch::fuzz::reader_accepts("class_labels", [&] {
      labels = isomatch::class_labels(classification, classification.shapes, classification.column_names[c]);
    });
    ISOMATCH_FUZZ_CHECK(found, "every shape of a classification has a label in each of its columns");
    // Column names are distinct and an exact name wins over a short one, so it is column c.
    ISOMATCH_FUZZ_CHECK(labels == classification.labels[c], "class_labels returns the column's labels");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = isomatch::fuzz::input_path(".csv");
  isomatch::fuzz::write_input(path, data, size);
  isomatch::Dissimilarity_table table;
  if (isomatch::fuzz::reader_accepts("read_dissimilarity_csv", [&] { table = isomatch::read_dissimilarity_csv(path); }))
    check_dissimilarity_round_trip(table);
  isomatch::Classification classification;
  if (isomatch::fuzz::reader_accepts("read_classification_csv", [&] {
        classification = isomatch::read_classification_csv(path);
      }))
    check_classification(classification);
  return 0;
}
