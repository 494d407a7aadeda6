// libFuzzer target for the `.isod` reader (isomatch::read_descriptor). The input is a
// descriptor file without its 4-byte CRC-32 trailer: the target appends the checksum of the
// input, so that mutations reach the parser instead of stopping at the checksum test (which
// a random corruption fails 2^32 - 1 times out of 2^32). The seeds are .isod files with their
// trailer cut off.
//
// Beyond "no crash, only isomatch::Error": what read_descriptor() accepts, write_descriptor()
// must write (in the layout it was read from: full for version 4, compact for 5) as a file
// read_descriptor() accepts again, and writing that one must give the same bytes (the writer
// and the reader agree on the format); a descriptor of versions 1 to 3 has no sorted feature
// and must be refused by the writer; and the matchings must take it: its dissimilarity to
// itself is 0 by BGM, FV and sorted, as descriptor_database.h promises.
#include "fuzz_support.h"

#include <isomatch/descriptor_database.h>
#include <isomatch/descriptors.h>

#include <boost/crc.hpp>

#include <cstddef>
#include <cstdint>
#include <exception>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace {

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using isomatch::Shape_descriptor;
  boost::crc_32_type crc;
  crc.process_bytes(data, size);
  std::vector<std::uint8_t> file(data, data + size);
  for (int i = 0; i < 4; ++i) file.push_back(static_cast<std::uint8_t>(crc.checksum() >> (8 * i)));
  const std::string path = isomatch::fuzz::input_path(".isod");
  isomatch::fuzz::write_input(path, file.data(), file.size());

  Shape_descriptor descriptor;
  if (!isomatch::fuzz::reader_accepts("read_descriptor", [&] { descriptor = isomatch::read_descriptor(path); }))
    return 0;
  const std::uint32_t version = isomatch::read_isod_version(path);
  const isomatch::Isod_version layout = isomatch::isod_layout(version);
  const std::string first = isomatch::fuzz::input_path("_first.isod"), second = isomatch::fuzz::input_path("_second.isod");
  const bool written = isomatch::fuzz::reader_accepts("write_descriptor", [&] {
    isomatch::write_descriptor(first, descriptor, layout);
  });
  if (version < static_cast<std::uint32_t>(isomatch::Isod_version::full)) {
    ISOMATCH_FUZZ_CHECK(!descriptor.has_sorted_feature(), "a descriptor of version 1 to 3 has a sorted feature");
    ISOMATCH_FUZZ_CHECK(!written, "a descriptor without its sorted feature was written");
  } else {
    ISOMATCH_FUZZ_CHECK(written, "a descriptor read from a file can be written");
    Shape_descriptor again;
    const bool reread = isomatch::fuzz::reader_accepts("read_descriptor", [&] { again = isomatch::read_descriptor(first); });
    ISOMATCH_FUZZ_CHECK(reread, "a written descriptor reads back");
    isomatch::write_descriptor(second, again, layout);
    ISOMATCH_FUZZ_CHECK(file_bytes(first) == file_bytes(second), "write(read(write(d))) has the bytes of write(d)");
  }
  for (const auto method : {isomatch::Matching_method::bipartite, isomatch::Matching_method::fiedler,
                            isomatch::Matching_method::sorted}) {
    double self = -1;
    try {
      self = isomatch::dissimilarity(descriptor, descriptor, method);
    } catch (const std::exception& e) {
      isomatch::fuzz::finding(std::string("dissimilarity of an accepted descriptor to itself threw: ") + e.what());
    }
    ISOMATCH_FUZZ_CHECK(self == 0, std::string(isomatch::matching_method_name(method)) + " dissimilarity to itself is " +
                                       std::to_string(self));
  }
  return 0;
}
