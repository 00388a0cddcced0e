// The corpus of bad input files (tests/firmware_host/bad_inputs/, cases.txt says how it is run):
// every file through every program that reads its kind, as a user would run them. Each run must
// end with exit code 2 in time (no crash, no hang), one line naming the file with the expected
// phrase, and nothing written. Then outputs that name an input: refused, the input untouched.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/run_command.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/support/test_paths.hpp"

namespace procam::test {
namespace {

namespace fs = std::filesystem;

struct CorpusRun {
  std::string command;  // with {file} still in it for "file:" runs
  std::string file;     // "" for a "case:"
  std::string named;    // what the message must name
  std::string phrase;
  int line = 0;  // in cases.txt
};

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return {};
  return s.substr(a, s.find_last_not_of(" \t") - a + 1);
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string part; std::getline(in, part, sep);) out.push_back(trim(part));
  return out;
}

fs::path corpusDir() {
  return sourceDir() / "tests" / "firmware_host" / "bad_inputs";
}

std::vector<CorpusRun> runsOf(const fs::path& cases) {
  std::vector<CorpusRun> runs;
  std::vector<std::string> commands;
  bool commands_open = false;
  std::ifstream in(cases);
  int line_no = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    line = trim(line);
    if (line.empty() || line[0] == '#') continue;
    if (line.rfind("command:", 0) == 0) {
      if (!commands_open) commands.clear();
      commands_open = true;
      commands.push_back(trim(line.substr(8)));
    } else if (line.rfind("file:", 0) == 0) {
      commands_open = false;
      const auto f = split(line.substr(5), '|');
      EXPECT_EQ(f.size(), 2u) << "cases.txt:" << line_no;
      if (f.size() != 2) continue;
      for (const auto& c : commands) runs.push_back({c, f[0], f[0], f[1], line_no});
    } else if (line.rfind("case:", 0) == 0) {
      const auto f = split(line.substr(5), '|');
      EXPECT_EQ(f.size(), 3u) << "cases.txt:" << line_no;
      if (f.size() == 3) runs.push_back({f[0], "", f[1], f[2], line_no});
    } else {
      ADD_FAILURE() << "cases.txt:" << line_no << ": not a command, file or case line";
    }
  }
  return runs;
}

std::string replaced(std::string s, const std::string& key, const std::string& value) {
  for (auto at = s.find(key); at != std::string::npos; at = s.find(key, at + value.size()))
    s.replace(at, key.size(), value);
  return s;
}

void writeFile(const fs::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary) << bytes;
}

template <class T>
std::string le(T v) {
  std::string s(sizeof v, '\0');
  std::memcpy(s.data(), &v, sizeof v);
  return s;
}

std::string repeat(const std::string& s, int n) {
  std::string out;
  out.reserve(s.size() * static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) out += s;
  return out;
}

const char* kMatrix =
    "!!opencv-matrix\n      rows: 3\n      cols: 3\n      dt: d\n"
    "      data: [ 1000., 0., 512., 0., 1000., 384., 0., 0., 1. ]\n";

// What cases.txt calls {gen}: files too large or too binary to keep in the corpus.
void generate(const fs::path& gen) {
  writeFile(gen / "deep_flow_100k.yml", "%YAML:1.0\n---\na: " + std::string(100000, '['));
  writeFile(gen / "deep_block_100k.yml", "%YAML:1.0\n---\na:\n  " + repeat("- ", 100000) + "x\n");
  writeFile(gen / "deep_maps_100k.yml", "%YAML:1.0\n---\n" + repeat("a: ", 100000) + "x\n");
  writeFile(gen / "deep_tags_50k.xml",
            "<?xml version=\"1.0\"?>\n<opencv_storage>\n" + repeat("<a>", 50000));
  writeFile(gen / "deep_100k.json", "{\"a\": " + std::string(100000, '['));
  writeFile(gen / "deep_unit_100k.yaml", "name: x\nprojectors: " + std::string(100000, '['));
  writeFile(gen / "deep_100k.gltf",
            "{\"asset\": {\"version\": \"2.0\"}, \"extras\": " + std::string(100000, '['));
  writeFile(gen / "big_unit.yaml",
            "name: big\n" + repeat("# " + std::string(98, 'x') + "\n", 2 * 1024 * 1024 / 100));
  const std::string binary = "ply\nformat binary_little_endian 1.0\n";
  const std::string xyz = "property float x\nproperty float y\nproperty float z\n";
  writeFile(gen / "vertex_2g.ply",
            binary + "element vertex 2147483648\n" + xyz + "end_header\n" + std::string(36, '\0'));
  writeFile(gen / "list_2g.ply", binary + "element vertex 3\n" + xyz +
                                     "element face 1\nproperty list uint int vertex_indices\n"
                                     "end_header\n" +
                                     std::string(36, '\0') + le<std::uint32_t>(2147483648u) +
                                     le<std::int32_t>(0));
  writeFile(gen / "face_index.ply", binary + "element vertex 3\n" + xyz +
                                        "element face 1\nproperty list uchar uint "
                                        "vertex_indices\nend_header\n" +
                                        std::string(36, '\0') + le<std::uint8_t>(3) + le(0u) +
                                        le(1u) + le(3000000000u));
  writeFile(gen / "good.ply",
            "ply\nformat ascii 1.0\nelement vertex 3\n" + xyz +
                "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
                "-500 -500 2000\n500 -500 2000\n0 500 2000\n3 0 1 2\n");
  const std::string device = std::string("   camera_matrix: ") + kMatrix +
                             "   distortion_coefficients: !!opencv-matrix\n      rows: 1\n"
                             "      cols: 5\n      dt: d\n      data: [ 0., 0., 0., 0., 0. ]\n"
                             "   image_width: 1024\n   image_height: 768\n";
  writeFile(
      gen / "good_rig.yml",
      "%YAML:1.0\n---\ncamera:\n" + device + "projector:\n" + device +
          "R: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
          "   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]\n"
          "T: !!opencv-matrix\n   rows: 3\n   cols: 1\n   dt: d\n   data: [ -100., 0., 0. ]\n");
  for (const char* dir : {"dir.yml", "dir.ply", "dir.gltf", "dir.tiff"})
    fs::create_directory(gen / dir);
  // A device under a name of the kind each reader wants.
  for (const char* zero : {"zero.ply", "zero.gltf", "zero.tiff", "zero.yml", "zero.bin"})
    fs::create_symlink("/dev/zero", gen / zero);
  writeFile(gen / "device_buffer.gltf",
            R"({"asset": {"version": "2.0"},
                "buffers": [{"byteLength": 12, "uri": "zero.bin"}],
                "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 12}],
                "accessors": [{"bufferView": 0, "componentType": 5126, "count": 1,
                               "type": "VEC3"}],
                "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
                "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}], "scene": 0})");
}

std::string programPath(const std::string& command) {
  if (command.rfind("procamd ", 0) == 0) return PROCAMD_BIN + command.substr(7);
  if (command.rfind("procam ", 0) == 0) return PROCAM_BIN + command.substr(6);
  ADD_FAILURE() << "not a procam program: " << command;
  return command;
}

std::vector<std::string> nonEmptyLines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);)
    if (!trim(l).empty() && l.rfind("(see ", 0) != 0) out.push_back(l);  // usage's pointer
  return out;
}

TEST(BadInputs, EveryFileInEveryReaderExitsTwoWithOneLineAndWritesNothing) {
  TempDir gen;
  generate(gen.path());
  const auto runs = runsOf(corpusDir() / "cases.txt");
  ASSERT_GE(runs.size(), 100u);
  for (const CorpusRun& r : runs) {
    TempDir out;
    auto expand = [&](std::string s) {
      s = replaced(s, "{file}", r.file);
      s = replaced(s, "{corpus}", corpusDir().string());
      s = replaced(s, "{gen}", gen.path().string());
      s = replaced(s, "{units}", (sourceDir() / "hw" / "units").string());
      return replaced(s, "{out}", out.path().string());
    };
    const std::string command = expand(r.command);
    const std::string named = expand(r.named);
    // 30 s is a hang for any of these: each fails on reading its first input.
    const auto result = runCommand("timeout -k 5 30 " + programPath(command));
    const std::string where = "cases.txt:" + std::to_string(r.line) + ": " + command;
    EXPECT_EQ(result.exit_code, 2) << where << "\n" << result.out;
    const auto lines = nonEmptyLines(result.out);
    EXPECT_EQ(lines.size(), 1u) << where << "\n" << result.out;
    EXPECT_NE(result.out.find(named), std::string::npos) << where << "\n" << result.out;
    EXPECT_NE(result.out.find(r.phrase), std::string::npos) << where << "\n" << result.out;
    EXPECT_NE(result.out.find("expected"), std::string::npos) << where << "\n" << result.out;
    EXPECT_EQ(out.entries(), 0u) << where << ": wrote into {out}";
  }
}

std::string contents(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(BadInputs, AnOutputOnAnInputIsRefusedAndTheInputKept) {
  TempDir gen;
  generate(gen.path());
  const fs::path rig = gen.path() / "good_rig.yml";
  const std::string before = contents(rig);
  const std::string g = gen.path().string();
  struct Clash {
    std::string command, phrase;
  };
  const std::vector<Clash> clashes = {
      {"procam scan --calib " + rig.string() + " --images " + g +
           " --layout opencv --proj 1024x768 --out " + rig.string(),
       "--out '" + rig.string() + "': the same file as --calib"},
      // The same file by another path.
      {"procam scan --calib " + rig.string() + " --images " + g +
           " --layout opencv --proj 1024x768 --out " + g + "/dir.yml/../good_rig.yml",
       "the same file as --calib"},
      {"procam scan --calib " + rig.string() + " --images " + g +
           " --layout opencv --proj 1024x768 --out " + g + "/c.ply --depth " + g +
           "/d.tiff --points " + g + "/d.tiff",
       "--points '" + g + "/d.tiff': the same file as --depth"},
      {"procam register --clouds " + g + "/good.ply " + g + "/good.ply --out " + g + "/good.ply",
       "the same file as --clouds"},
      // render writes projector<i>_frame.png and the like into --out: one of them is the scene.
      {"procam render --calib " + rig.string() + " --mesh " + g + "/good.ply --eye 0,0,-1000 " +
           "--scene " + g + "/dir.gltf/projector0_frame.png --out " + g + "/dir.gltf",
       "the same file as --scene"},
      {"procamd --unit " + (sourceDir() / "hw/units/default.yaml").string() +
           " --simulate --mode run --calib " + g + "/calib_recovered.yml --out " + g,
       "--out (calib_recovered.yml)"},
      {"procamd --unit " + (sourceDir() / "hw/units/default.yaml").string() +
           " --simulate --mode timing --duration 1s --clock modelled --costs " + rig.string() +
           " --record-costs " + rig.string(),
       "--record-costs"},
  };
  writeFile(gen.path() / "calib_recovered.yml", before);
  writeFile(gen.path() / "dir.gltf" / "projector0_frame.png", before);
  for (const auto& c : clashes) {
    const auto r = runCommand("timeout -k 5 30 " + programPath(c.command));
    EXPECT_EQ(r.exit_code, 2) << c.command << "\n" << r.out;
    EXPECT_NE(r.out.find(c.phrase), std::string::npos) << c.command << "\n" << r.out;
    EXPECT_NE(r.out.find("expected"), std::string::npos) << r.out;
  }
  EXPECT_EQ(contents(rig), before);
  EXPECT_EQ(contents(gen.path() / "calib_recovered.yml"), before);
  EXPECT_EQ(contents(gen.path() / "dir.gltf" / "projector0_frame.png"), before);
}

TEST(BadInputs, AFixedOutputNameThatIsAnInputIsRefused) {
  TempDir dir;
  // A capture named like one of decode's outputs, in the folder it would write to.
  const fs::path mask = dir.path() / "mask.png";
  writeFile(mask, "not really a png");
  const auto r = runCommand(programPath("procam decode --layout opencv --proj 1024x768 --images " +
                                        dir.path().string() + " --out " + dir.path().string()));
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("the same file as --images"), std::string::npos) << r.out;
  EXPECT_EQ(contents(mask), "not really a png");
}

// Values from files and options reach the terminal as text, never as control sequences: a
// unit file's name that sets the terminal's title and colours is shown as \x1b..., in every
// program that reads it, and so is an option's value.
TEST(BadInputs, ValuesAreShownPrintableNeverAsTerminalControls) {
  TempDir dir;
  const std::string esc = "\x1b]0;owned\x07\x1b[31m";
  std::ifstream in(sourceDir() / "hw/units/default.yaml");
  std::string unit((std::istreambuf_iterator<char>(in)), {});
  const auto at = unit.find("name: wall_north");
  ASSERT_NE(at, std::string::npos);
  unit.replace(at, 16, "name: \"" + esc + "\"");
  const fs::path bad_unit = dir.path() / "unit.yaml";
  writeFile(bad_unit, unit);
  const std::vector<std::string> commands = {
      "procam plan --unit " + bad_unit.string(),
      "procamd --unit " + bad_unit.string() + " --simulate --mode run --frames 60 --out " +
          (dir.path() / "o").string(),
      "procam scan --calib x.yml --images . --out c.ply --triangulate \"$(printf '\\033[2J')\"",
  };
  for (const auto& c : commands) {
    const auto r = runCommand("timeout -k 5 30 " + programPath(c));
    EXPECT_EQ(r.exit_code, 2) << c << "\n" << r.out;
    EXPECT_EQ(r.out.find('\x1b'), std::string::npos) << c << ": a raw ESC reached the terminal";
    EXPECT_EQ(r.out.find('\x07'), std::string::npos) << c;
    EXPECT_NE(r.out.find("\\x1b"), std::string::npos) << c << "\n" << r.out;
  }
}

}  // namespace
}  // namespace procam::test
