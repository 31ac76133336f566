#include "scene/scene_json.h"

#include <google/protobuf/util/json_util.h>

#include <fstream>
#include <sstream>
#include <string_view>

#include "core/common/log_escape.h"

namespace modalfold::scene {
namespace {

/// Protobuf reports an unknown key as "(mesh.rectangle) foo: Cannot find field."; turn it
/// into "mesh.rectangle.foo: unknown field" (top level: "foo: Cannot find field."), the key
/// escaped and cut as wire text is. Other messages pass through unchanged. Read by hand, not
/// with std::regex: libstdc++'s matcher recurses once per character, and a scene with a
/// megabyte-long key overflowed the stack.
std::string describe_json_error(const std::string& message) {
  constexpr std::string_view kUnknown = ": Cannot find field";
  std::string_view text = message;
  if (text.ends_with('.')) text.remove_suffix(1);
  if (!text.ends_with(kUnknown)) return message;
  text.remove_suffix(kUnknown.size());
  std::string parent;
  if (const size_t close = text.find(')');
      text.starts_with('(') && close != std::string_view::npos) {
    parent = std::string(text.substr(1, close - 1));
    text.remove_prefix(close + 1);
    if (text.starts_with(' ')) text.remove_prefix(1);
  }
  const std::string field = escape_for_log(text);
  return (parent.empty() ? field : parent + "." + field) + ": unknown field";
}

}  // namespace

StatusOr<v1::Scene> parse_scene_json(const std::string& text) {
  v1::Scene scene;
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;
  const auto status = google::protobuf::util::JsonStringToMessage(text, &scene, options);
  if (!status.ok()) {
    return invalid_argument("scene JSON: " + describe_json_error(std::string(status.message())));
  }
  return scene;
}

StatusOr<v1::Scene> read_scene_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return not_found("scene file '" + path + "': cannot open");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return not_found("scene file '" + path + "': read error");
  auto scene = parse_scene_json(text.str());
  if (!scene.ok()) {
    return Status(scene.status().code(), path + ": " + scene.status().message());
  }
  return scene;
}

std::string to_scene_json(const v1::Scene& scene) {
  google::protobuf::util::JsonPrintOptions options;
  options.add_whitespace = true;
  options.preserve_proto_field_names = true;
  std::string json;
  // Printing a well-formed message cannot fail (no Any fields in Scene).
  (void)google::protobuf::util::MessageToJsonString(scene, &json, options);
  return json;
}

Status write_scene_file(const std::string& path, const v1::Scene& scene) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return not_found("scene file '" + path + "': cannot open for writing");
  out << to_scene_json(scene);
  out.flush();
  if (!out) return {StatusCode::kResourceExhausted, "scene file '" + path + "': write failed"};
  return {};
}

}  // namespace modalfold::scene
