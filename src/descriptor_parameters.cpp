#include <isomatch/descriptor_parameters.h>

#include <isomatch/exceptions.h>

#include <cerrno>
#include <cstdlib>
#include <iterator>
#include <locale>
#include <sstream>
#include <type_traits>

namespace isomatch {
namespace {

// ----- the text form of one value, by type -----

constexpr const char* simplification_names[] = {"none", "paper_epsilon", "persistence"};
constexpr const char* sampling_strategy_names[] = {"ours", "fps", "uniform", "anchored_fps"};
constexpr const char* distance_names[] = {"geodesic", "diffusion", "biharmonic"};
static_assert(std::size(simplification_names) == std::size_t(Critical_point_simplification::persistence) + 1);
static_assert(std::size(sampling_strategy_names) == std::size_t(Sampling_strategy::anchored_fps) + 1);
static_assert(std::size(distance_names) == std::size_t(Descriptor_distance::biharmonic) + 1);

template <typename Enum, std::size_t N>
const char* name_of(Enum value, const char* const (&names)[N]) {
  const auto i = static_cast<std::size_t>(value);
  return i < N ? names[i] : "invalid";
}

// Booleans as 0/1, integers in decimal, reals with the stream's precision.
template <typename Number>
void write_value(std::ostream& out, Number value) {
  static_assert(std::is_arithmetic_v<Number>);
  if constexpr (std::is_same_v<Number, bool>) out << (value ? 1 : 0);
  else out << value;
}
void write_value(std::ostream& out, Critical_point_simplification value) { out << enumerator_name(value); }
void write_value(std::ostream& out, Sampling_strategy value) { out << enumerator_name(value); }
void write_value(std::ostream& out, Descriptor_distance value) { out << enumerator_name(value); }

[[noreturn]] void invalid_value(const std::string& name, const std::string& text, const std::string& expected) {
  throw Parameter_error("parameter " + name + " has the invalid value '" + text + "' (expected " + expected + ")");
}

template <typename Integer>
void read_integer(const std::string& text, const std::string& name, Integer& out) {
  char* end = nullptr;
  errno = 0;
  const unsigned long long v = std::strtoull(text.c_str(), &end, 10);
  if (text.empty() || text[0] == '-' || *end != '\0' || errno != 0 ||
      v > static_cast<unsigned long long>(std::numeric_limits<Integer>::max()))
    invalid_value(name, text, "a non-negative integer");
  out = static_cast<Integer>(v);
}

template <typename Integer, typename = std::enable_if_t<std::is_integral_v<Integer> && !std::is_same_v<Integer, bool>>>
void read_value(const std::string& text, const std::string& name, Integer& out) {
  read_integer(text, name, out);
}

void read_value(const std::string& text, const std::string& name, double& out) {
  std::istringstream in(text);
  in.imbue(std::locale::classic());
  double v = 0;
  in >> v;
  if (text.empty() || !in || in.peek() != std::char_traits<char>::eof()) invalid_value(name, text, "a number");
  out = v;
}

void read_value(const std::string& text, const std::string& name, bool& out) {
  if (text != "0" && text != "1") invalid_value(name, text, "0 or 1");
  out = text == "1";
}

template <typename Enum, std::size_t N>
void read_choice(const std::string& text, const std::string& name, const char* const (&names)[N], Enum& out) {
  for (std::size_t i = 0; i < N; ++i)
    if (text == names[i]) {
      out = static_cast<Enum>(i);
      return;
    }
  std::string expected;
  for (std::size_t i = 0; i < N; ++i) expected += (i ? (i + 1 < N ? ", " : " or ") : "") + std::string(names[i]);
  invalid_value(name, text, expected);
}

void read_value(const std::string& text, const std::string& name, Critical_point_simplification& out) {
  read_choice(text, name, simplification_names, out);
}
void read_value(const std::string& text, const std::string& name, Sampling_strategy& out) {
  read_choice(text, name, sampling_strategy_names, out);
}
void read_value(const std::string& text, const std::string& name, Descriptor_distance& out) {
  read_choice(text, name, distance_names, out);
}

// ----- ranges: numbers only -----

template <typename T>
void check_range(T value, T minimum, T maximum, const char* name) {
  if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
    if (!(value >= minimum && value <= maximum)) {
      std::ostringstream message;
      message.precision(17);
      message << name << " must be ";
      if (maximum == std::numeric_limits<T>::max()) message << "at least " << minimum;
      else message << "in [" << minimum << ", " << maximum << "]";
      message << ", got " << value;
      throw Parameter_error(message.str());
    }
  }
}

}  // namespace

const char* enumerator_name(Critical_point_simplification value) { return name_of(value, simplification_names); }
const char* enumerator_name(Sampling_strategy value) { return name_of(value, sampling_strategy_names); }
const char* enumerator_name(Descriptor_distance value) { return name_of(value, distance_names); }

bool Descriptor_parameters::operator==(const Descriptor_parameters& other) const {
#define ISOMATCH_descriptor_parameter(name, type, default_value, minimum, maximum, flag, help, origin) \
  if (!(name == other.name)) return false;
#include <isomatch/internal/descriptor_parameter_list.h>
#undef ISOMATCH_descriptor_parameter
  return true;
}

std::string Descriptor_parameters::to_string() const {
  std::ostringstream s;
  s.imbue(std::locale::classic());
  s.precision(17);
  const char* separator = "";
#define ISOMATCH_descriptor_parameter(name, type, default_value, minimum, maximum, flag, help, origin) \
  s << separator << #name "=";                                                                         \
  write_value(s, name);                                                                                \
  separator = " ";
#include <isomatch/internal/descriptor_parameter_list.h>
#undef ISOMATCH_descriptor_parameter
  return s.str();
}

void set_descriptor_parameter(Descriptor_parameters& p, const std::string& name, const std::string& value) {
#define ISOMATCH_descriptor_parameter(parameter, type, default_value, minimum, maximum, flag, help, origin) \
  if (name == #parameter) return read_value(value, name, p.parameter);
#include <isomatch/internal/descriptor_parameter_list.h>
#undef ISOMATCH_descriptor_parameter
  throw Parameter_error("unknown descriptor parameter '" + name + "'");
}

Descriptor_parameters parse_descriptor_parameters(const std::string& text, const std::string& source) {
  Descriptor_parameters p;
  std::istringstream tokens(text);
  std::string token;
  while (tokens >> token) {
    const std::size_t equals = token.find('=');
    if (equals == std::string::npos || equals == 0)
      throw Input_error(source + ": expected name=value in the parameters, found '" + token + "'");
    try {
      set_descriptor_parameter(p, token.substr(0, equals), token.substr(equals + 1));
    } catch (const Parameter_error& e) {
      throw Input_error(source + ": " + e.what() + " (made by another isomatch version?)");
    }
  }
  // Missing or repeated keys, or a to_string() that has gained a parameter since, show up here.
  if (p.to_string() != text)
    throw Input_error(source + ": the descriptor parameters\n  " + text + "\nare not those this isomatch writes:\n  " +
                      p.to_string() + "\n(missing or repeated parameter, or another isomatch version)");
  return p;
}

void validate_descriptor_parameters(const Descriptor_parameters& p) {
#define ISOMATCH_descriptor_parameter(name, type, default_value, minimum, maximum, flag, help, origin) \
  check_range<type>(p.name, minimum, maximum, #name);
#include <isomatch/internal/descriptor_parameter_list.h>
#undef ISOMATCH_descriptor_parameter
}

}  // namespace isomatch
