// parse_ply / format_ply: ASCII and binary bodies, skipped properties and elements, bad
// input, truncation, exact round trips.
#include <gtest/gtest.h>

#include <bit>
#include <cfloat>
#include <cstdint>
#include <random>
#include <string>
#include <type_traits>
#include <vector>

#include "core/mesh/mesh_io.h"
#include "mesh_test_util.h"

namespace modalfold {
namespace {

/// Appends little-endian values to a byte string, for hand-made binary PLY bodies.
class Bytes {
 public:
  explicit Bytes(std::string header) : bytes_(std::move(header)) {}
  template <class T>
  Bytes& put(T value) {
    using Bits = std::conditional_t<
        sizeof(T) == 8, uint64_t,
        std::conditional_t<sizeof(T) == 4, uint32_t,
                           std::conditional_t<sizeof(T) == 2, uint16_t, uint8_t>>>;
    const auto bits = std::bit_cast<Bits>(value);
    for (size_t k = 0; k < sizeof(T); ++k) bytes_ += static_cast<char>((bits >> (8 * k)) & 0xFF);
    return *this;
  }
  const std::string& str() const { return bytes_; }

 private:
  std::string bytes_;
};

TriangleMesh parse_ok(const std::string& bytes) {
  StatusOr<TriangleMesh> mesh = parse_ply(bytes);
  EXPECT_TRUE(mesh.ok()) << mesh.status().to_string();
  return mesh.ok() ? *mesh : TriangleMesh();
}

TEST(ParsePly, AsciiSkipsOtherPropertiesAndElementsAndFansPolygons) {
  const std::string text =
      "ply\r\nformat ascii 1.0\r\ncomment made by hand\nobj_info nothing\n"
      "element vertex 4\nproperty float x\nproperty uchar red\nproperty double y\n"
      "property list uchar int tags\nproperty float z\n"
      "element material 2\nproperty list int float weights\nproperty int id\n"
      "element face 2\nproperty uchar flags\nproperty list uchar uint vertex_indices\n"
      "property float quality\nend_header\n"
      "0 255 0 2 7 8 0\n1 0 0 0 0\n1 1 1 3 1 2 3 0.5\n0 9 1 0 0\n"
      "3 0.5 0.25 0.125 1\n0 2\n"
      "1 4 0 1 2 3 0.9\n"
      "0 3 0 2 1 0.1\n";
  const TriangleMesh mesh = parse_ok(text);
  ASSERT_EQ(mesh.vertex_count(), 4);
  EXPECT_TRUE(mesh.vertices.row(2) == Eigen::RowVector3d(1.0, 1.0, 0.5)) << mesh.vertices.row(2);
  FaceMatrix expected(3, 3);
  expected << 0, 1, 2, 0, 2, 3, 0, 2, 1;
  EXPECT_EQ(mesh.faces, expected);
}

TEST(ParsePly, FaceElementMayComeBeforeVertices) {
  const TriangleMesh mesh = parse_ok(
      "ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int vertex_index\n"
      "element vertex 3\nproperty double x\nproperty double y\nproperty double z\nend_header\n"
      "3 2 1 0\n0 0 0\n1 0 0\n0 1 0\n");
  ASSERT_EQ(mesh.face_count(), 1);
  EXPECT_EQ(mesh.faces(0, 0), 2);
  EXPECT_EQ(mesh.vertices(1, 0), 1.0);
}

/// A binary square of two triangles with float32 x y z, extra vertex properties and the
/// face list typed `count_type item_type`.
template <class Count, class Item>
std::string binary_square(const std::string& count_type, const std::string& item_type) {
  Bytes bytes(
      "ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\n"
      "property float y\nproperty uchar red\nproperty float z\nproperty double w\n"
      "element edge 1\nproperty int vertex1\nproperty int vertex2\n"
      "element face 2\nproperty list " +
      count_type + " " + item_type +
      " vertex_indices\n"
      "property short flags\nend_header\n");
  const float xy[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0.25f, 1}};
  for (const auto& p : xy) bytes.put(p[0]).put(p[1]).put(uint8_t{200}).put(0.5f).put(-1.0);
  bytes.put(int32_t{0}).put(int32_t{1});
  bytes.put(static_cast<Count>(3)).put(Item{0}).put(Item{1}).put(Item{2}).put(int16_t{-7});
  bytes.put(static_cast<Count>(3)).put(Item{0}).put(Item{2}).put(Item{3}).put(int16_t{-7});
  return bytes.str();
}

void expect_binary_square(const std::string& bytes) {
  const TriangleMesh mesh = parse_ok(bytes);
  ASSERT_EQ(mesh.vertex_count(), 4);
  EXPECT_TRUE(mesh.vertices.row(3) == Eigen::RowVector3d(0.25, 1.0, 0.5)) << mesh.vertices.row(3);
  FaceMatrix expected(2, 3);
  expected << 0, 1, 2, 0, 2, 3;
  EXPECT_EQ(mesh.faces, expected);
}

TEST(ParsePly, BinaryWithEveryListTypeAndSkippedProperties) {
  expect_binary_square(binary_square<uint8_t, int32_t>("uchar", "int"));
  expect_binary_square(binary_square<uint8_t, uint32_t>("uchar", "uint"));
  expect_binary_square(binary_square<int32_t, int32_t>("int", "int"));
  expect_binary_square(binary_square<uint32_t, uint32_t>("uint", "uint"));
  expect_binary_square(binary_square<uint16_t, int16_t>("ushort", "short"));
}

TEST(ParsePly, TruncatedBinaryIsAnErrorAtEveryLength) {
  const std::string bytes = binary_square<uint8_t, int32_t>("uchar", "int");
  for (size_t length = 0; length < bytes.size(); ++length) {
    StatusOr<TriangleMesh> mesh = parse_ply(bytes.substr(0, length));
    EXPECT_FALSE(mesh.ok()) << "length " << length;
  }
}

TEST(ParsePly, NeverCrashesOnGarbageBodies) {
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> byte(0, 255);
  const std::string header =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\n"
      "property list int int vertex_indices\nend_header\n";
  for (int trial = 0; trial < 300; ++trial) {
    std::string body(trial % 80, '\0');
    for (char& c : body) c = static_cast<char>(byte(rng));
    StatusOr<TriangleMesh> mesh = parse_ply(header + body);
    if (mesh.ok()) {
      EXPECT_EQ(mesh->vertex_count(), 3);
      EXPECT_TRUE(mesh->faces.size() == 0 || mesh->faces.maxCoeff() < 3);
    }
  }
}

struct BadPlyInput {
  std::string bytes;
  std::string message;  ///< expected substring; the code is always INVALID_ARGUMENT
};

std::string header(const std::string& format, const std::string& elements) {
  return "ply\nformat " + format + " 1.0\n" + elements + "end_header\n";
}

const std::string kXyz = "property float x\nproperty float y\nproperty float z\n";
const std::string kTriangleElements =
    "element vertex 3\n" + kXyz + "element face 1\nproperty list uchar int vertex_indices\n";
const std::string kTriangleVertices = "0 0 0\n1 0 0\n0 1 0\n";

TEST(ParsePly, RejectsMalformedInput) {
  const std::vector<BadPlyInput> cases = {
      {"", "not a PLY file"},
      {"plx\nformat ascii 1.0\nend_header\n", "not a PLY file"},
      {"ply\nelement vertex 0\n" + kXyz + "end_header\n", "no format line"},
      {"ply\nformat ascii 1.0\nelement vertex 0\n", "no end_header line"},
      {header("binary_big_endian", kTriangleElements),
       "unsupported PLY format 'binary_big_endian'"},
      {header("ebcdic", kTriangleElements), "line 2: unsupported PLY format 'ebcdic'"},
      {header("ascii", "property float x\n"), "line 3: PLY property before any element"},
      {header("ascii", "element vertex 3\nproperty float16 x\n"), "unknown PLY type"},
      {header("ascii", "element vertex 3\nproperty float\n"), "malformed PLY property line"},
      {header("ascii", "element vertex -1\n" + kXyz), "line 3: element 'vertex' has count '-1'"},
      {header("ascii", "element vertex 99999999999\n" + kXyz), "not in [0, 2^31)"},
      {header("ascii", "element face 1\nproperty list float int vertex_indices\n"),
       "needs an integer length type"},
      {header("ascii", "elephant vertex 3\n"), "line 3: unexpected PLY header line 'elephant"},
      {header("ascii", "element face 0\nproperty list uchar int vertex_indices\n"),
       "no 'vertex' element"},
      {header("ascii", "element vertex 3\nproperty float x\nproperty float y\n"),
       "needs scalar properties x, y and z"},
      {header("ascii", "element vertex 3\n" + kXyz + "element face 1\nproperty int n\n") +
           kTriangleVertices + "3\n",
       "no 'vertex_indices' list"},
      {header("ascii", "element vertex 3\n" + kXyz +
                           "element face 1\nproperty list uchar float vertex_indices\n"),
       "needs an integer item type"},
      {header("ascii", "element vertex 1000000000\n" + kXyz) + "0 0 0\n",
       "element 'vertex' declares 1000000000 entries"},
      {header("binary_little_endian", "element vertex 2147483647\n" + kXyz), "declares"},
      {header("binary_little_endian", "element vertex 0\n" + kXyz +
                                          "element face 2000000000\n"
                                          "property list uint int vertex_indices\n") +
           std::string(64, '\0'),
       "element 'face' declares 2000000000 entries"},
      {header("ascii", kTriangleElements) + "0 0 0\n1 0 0\n0 1\n", "the PLY body ends early"},
      {header("ascii", kTriangleElements) + "0 0 0\n1 0 0\n0 1 abc\n3 0 1 2\n",
       "line 12: cannot read 'abc' as a number"},
      {header("ascii", kTriangleElements) + kTriangleVertices + "3 0 1 2.5\n",
       "line 13: cannot read '2.5' as an integer"},
      {header("ascii", kTriangleElements) + kTriangleVertices + "3 0 1 7\n",
       "line 13: face index 7 out of range (3 vertices)"},
      {header("ascii", kTriangleElements) + kTriangleVertices + "3 0 -1 2\n",
       "face index -1 out of range (3 vertices)"},
      {header("ascii", kTriangleElements) + kTriangleVertices + "2 0 1\n",
       "line 13: face with 2 vertices (need at least 3)"},
      {header("ascii", "element vertex 3\n" + kXyz +
                           "element face 1\nproperty list int int vertex_indices\n") +
           kTriangleVertices + "-1\n 0 0 0\n",
       "negative length of list 'vertex_indices'"},
      {Bytes(header("binary_little_endian", kTriangleElements))
           .put(0.f)
           .put(0.f)
           .put(0.f)
           .put(1.f)
           .put(0.f)
           .put(0.f)
           .put(0.f)
           .put(1.f)
           .put(0.f)
           .put(uint8_t{3})
           .put(int32_t{0})
           .put(int32_t{1})
           .put(int32_t{5})
           .str(),
       "face 0 (byte "},
  };
  for (const BadPlyInput& bad : cases) {
    StatusOr<TriangleMesh> mesh = parse_ply(bad.bytes);
    ASSERT_FALSE(mesh.ok()) << bad.bytes;
    EXPECT_EQ(mesh.status().code(), StatusCode::kInvalidArgument) << bad.bytes;
    EXPECT_NE(mesh.status().message().find(bad.message), std::string::npos)
        << "input:\n"
        << bad.bytes << "\nmessage: " << mesh.status().message();
  }
}

TriangleMesh random_mesh(int vertex_count, int face_count, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-300, 300);
  std::uniform_int_distribution<int> index(0, vertex_count - 1);
  TriangleMesh mesh;
  mesh.vertices.resize(vertex_count, 3);
  for (int k = 0; k < mesh.vertices.size(); ++k) {
    mesh.vertices.data()[k] = mantissa(rng) * std::pow(10.0, exponent(rng));
  }
  mesh.vertices.row(0) << -0.0, DBL_TRUE_MIN, DBL_MAX;
  mesh.faces.resize(face_count, 3);
  for (int k = 0; k < mesh.faces.size(); ++k) mesh.faces.data()[k] = index(rng);
  return mesh;
}

TEST(FormatPly, RoundTripIsBitExactInBothFormats) {
  const TriangleMesh mesh = random_mesh(50, 70, 5);
  for (const PlyFormat format : {PlyFormat::kAscii, PlyFormat::kBinaryLittleEndian}) {
    StatusOr<TriangleMesh> back = parse_ply(format_ply(mesh, format));
    ASSERT_TRUE(back.ok()) << back.status().to_string();
    EXPECT_TRUE(testing::bit_identical(mesh, *back));
  }
}

TEST(FormatPly, BinaryBodyIsRawDoublesAndInt32Indices) {
  const TriangleMesh mesh = random_mesh(5, 4, 9);
  const std::string ascii = format_ply(mesh, PlyFormat::kAscii);
  const std::string binary = format_ply(mesh, PlyFormat::kBinaryLittleEndian);
  const size_t body = binary.find("end_header\n") + std::string("end_header\n").size();
  EXPECT_EQ(binary.size() - body, 5u * 3 * sizeof(double) + 4u * (1 + 3 * sizeof(int32_t)));
  EXPECT_NE(ascii.find("format ascii 1.0\n"), std::string::npos);
}

}  // namespace
}  // namespace modalfold
