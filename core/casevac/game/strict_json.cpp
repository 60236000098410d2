#include "casevac/game/strict_json.h"

#include <set>

namespace casevac {
namespace {

using Json = nlohmann::json;

// The DOM parser, keeping the parser's message instead of throwing it, and naming every key
// that appears twice in one object (the DOM keeps the last).
class StrictParser : public nlohmann::detail::json_sax_dom_parser<Json> {
 public:
  using Base = nlohmann::detail::json_sax_dom_parser<Json>;
  explicit StrictParser(Json& result) : Base(result, false) {}

  bool null() { return value() && Base::null(); }
  bool boolean(bool b) { return value() && Base::boolean(b); }
  bool number_integer(number_integer_t n) { return value() && Base::number_integer(n); }
  bool number_unsigned(number_unsigned_t n) { return value() && Base::number_unsigned(n); }
  bool number_float(number_float_t n, const string_t& text) {
    return value() && Base::number_float(n, text);
  }
  bool string(string_t& text) { return value() && Base::string(text); }
  bool start_object(std::size_t length) { return open(true) && Base::start_object(length); }
  bool start_array(std::size_t length) { return open(false) && Base::start_array(length); }
  bool end_object() {
    frames_.pop_back();
    return Base::end_object();
  }
  bool end_array() {
    frames_.pop_back();
    return Base::end_array();
  }
  bool key(string_t& name) {
    Frame& frame = frames_.back();
    if (!frame.keys.insert(name).second) {
      duplicates.push_back(json_member(frame.path, name) + ": appears twice (duplicate key)");
    }
    frame.key = name;
    return Base::key(name);
  }
  bool parse_error(std::size_t /*position*/, const std::string& /*last_token*/,
                   const nlohmann::detail::exception& exception) {
    std::string what = exception.what();
    const auto bracket = what.find("] ");
    if (what.rfind("[json.exception", 0) == 0 && bracket != std::string::npos) {
      what = what.substr(bracket + 2);
    }
    message = "malformed JSON: " + what;
    return false;
  }

  std::string message;                  ///< why parsing stopped
  std::vector<std::string> duplicates;  ///< the repeated keys

 private:
  struct Frame {
    bool object = false;
    std::string path;
    std::set<std::string> keys;  // objects: the keys so far
    std::string key;             // objects: the current key
    std::size_t index = 0;       // arrays: the next element's index
  };

  // The path of the value that starts now (advancing the enclosing array's index).
  std::string next_path() {
    if (frames_.empty()) return "";
    Frame& frame = frames_.back();
    return frame.object ? json_member(frame.path, frame.key)
                        : json_element(frame.path, frame.index++);
  }
  bool value() {
    if (!frames_.empty() && !frames_.back().object) ++frames_.back().index;
    return true;
  }
  bool open(bool object) {
    Frame frame;
    frame.object = object;
    frame.path = next_path();
    frames_.push_back(std::move(frame));
    return true;
  }

  std::vector<Frame> frames_;
};

}  // namespace

std::string json_member(const std::string& path, std::string_view key) {
  return path.empty() ? shortened(key) : path + "." + shortened(key);
}

std::string json_element(const std::string& path, std::size_t index) {
  return path + "[" + std::to_string(index) + "]";
}

Result<StrictJson> parse_strict_json(std::string_view text, std::size_t max_bytes) {
  CASEVAC_CHECK_OK(check_json_limits(text, max_bytes));
  StrictJson parsed;
  StrictParser parser(parsed.value);
  if (!Json::sax_parse(text.begin(), text.end(), &parser)) return invalid_input(parser.message);
  parsed.duplicates = std::move(parser.duplicates);
  return parsed;
}

}  // namespace casevac
