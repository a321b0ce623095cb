// Tests of the documentation (README.md and docs/**/*.md), in the manner of doctests: every
// relative link resolves, to a file and to a heading where it names one; every command shown
// in a ```sh block that starts with `durer ` runs as shown and exits 0; the option lists of
// docs/usage.md are what `durer COMMAND --help` prints (DURER_UPDATE_DOCS=1 rewrites them);
// and no page, nor any source file, speaks of the history of the work that built it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "tests/test_support.h"

namespace fs = std::filesystem;

namespace {

const fs::path kSource = DURER_SOURCE_DIR;

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::string trim_left(const std::string& s) {
  const size_t i = s.find_first_not_of(" \t");
  return i == std::string::npos ? "" : s.substr(i);
}

// README.md and every Markdown page under docs/, in a fixed order.
std::vector<fs::path> documentation_pages() {
  std::vector<fs::path> pages = {kSource / "README.md"};
  for (const auto& entry : fs::recursive_directory_iterator(kSource / "docs"))
    if (entry.is_regular_file() && entry.path().extension() == ".md") pages.push_back(entry.path());
  std::sort(pages.begin() + 1, pages.end());
  return pages;
}

std::string in_repository(const fs::path& p) { return fs::relative(p, kSource).string(); }

// A fenced code block: its info string ("sh", "json", or empty), its first line (1-based)
// and its lines, with the fence's indentation removed.
struct CodeBlock {
  std::string info;
  int line = 0;
  std::vector<std::string> lines;
};

// The page's lines outside fenced code blocks (blank inside them, so that line numbers hold),
// and its code blocks.
void split_page(const std::string& text, std::vector<std::string>& prose, std::vector<CodeBlock>& blocks) {
  const std::vector<std::string> lines = lines_of(text);
  bool inside = false;
  size_t indent = 0;
  for (size_t i = 0; i < lines.size(); ++i) {
    const std::string t = trim_left(lines[i]);
    if (t.rfind("```", 0) == 0) {
      if (!inside) {
        inside = true;
        indent = lines[i].size() - t.size();
        blocks.push_back({t.substr(3), int(i + 1), {}});
      } else {
        inside = false;
      }
      prose.emplace_back();
      continue;
    }
    if (inside) {
      size_t strip = 0;
      while (strip < indent && strip < lines[i].size() && lines[i][strip] == ' ') ++strip;
      blocks.back().lines.push_back(lines[i].substr(strip));
      prose.emplace_back();
    } else {
      prose.push_back(lines[i]);
    }
  }
}

// A line without its inline code spans (`...`), where a link is only text.
std::string without_code_spans(const std::string& line) {
  std::string out;
  bool code = false;
  for (char c : line) {
    if (c == '`') code = !code;
    else if (!code) out += c;
  }
  return out;
}

// GitHub's anchor for a heading: lower case, punctuation other than '-' and '_' dropped,
// spaces as '-'; bytes of non-ASCII characters are kept.
std::string slug(const std::string& heading) {
  std::string out;
  for (unsigned char c : heading) {
    if (c >= 0x80 || std::isalnum(c) || c == '-' || c == '_') out += char(std::tolower(c));
    else if (c == ' ') out += '-';
  }
  return out;
}

// The anchors of a page's headings, with GitHub's -1, -2 ... for repeated ones.
std::set<std::string> anchors_of(const fs::path& page) {
  std::vector<std::string> prose;
  std::vector<CodeBlock> blocks;
  split_page(read_file(page), prose, blocks);
  std::set<std::string> anchors;
  std::map<std::string, int> seen;
  for (const std::string& line : prose) {
    if (line.empty() || line[0] != '#') continue;
    const size_t text = line.find_first_not_of('#');
    if (text == std::string::npos || line[text] != ' ') continue;
    std::string heading = line.substr(text + 1);
    while (!heading.empty() && (heading.back() == '#' || heading.back() == ' ')) heading.pop_back();
    const std::string s = slug(heading);
    const int n = seen[s]++;
    anchors.insert(n == 0 ? s : s + "-" + std::to_string(n));
  }
  return anchors;
}

TEST(Docs, EveryRelativeLinkResolvesToAFileAndHeading) {
  const std::regex link(R"(\]\(([^)\s]+)(\s+"[^"]*")?\))");
  int checked = 0;
  for (const fs::path& page : documentation_pages()) {
    std::vector<std::string> prose;
    std::vector<CodeBlock> blocks;
    split_page(read_file(page), prose, blocks);
    for (size_t i = 0; i < prose.size(); ++i) {
      const std::string line = without_code_spans(prose[i]);
      for (auto m = std::sregex_iterator(line.begin(), line.end(), link); m != std::sregex_iterator(); ++m) {
        const std::string target = (*m)[1];
        if (target.rfind("http://", 0) == 0 || target.rfind("https://", 0) == 0 || target.rfind("mailto:", 0) == 0)
          continue;
        const std::string where = in_repository(page) + ":" + std::to_string(i + 1) + ": " + target;
        const size_t hash = target.find('#');
        const std::string file = target.substr(0, hash);
        const std::string anchor = hash == std::string::npos ? "" : target.substr(hash + 1);
        const fs::path resolved = file.empty() ? page : (page.parent_path() / file).lexically_normal();
        ++checked;
        EXPECT_TRUE(fs::exists(resolved)) << where << ": no such file";
        const std::string root = kSource.lexically_normal().string();
        EXPECT_EQ(resolved.string().rfind(root, 0), 0u) << where << ": outside the repository";
        if (!anchor.empty() && fs::exists(resolved) && resolved.extension() == ".md") {
          EXPECT_TRUE(anchors_of(resolved).count(anchor)) << where << ": no heading with anchor #" << anchor;
        }
      }
    }
  }
  EXPECT_GT(checked, 20);
}

// Every ```sh line that starts with "durer " runs, in order, page by page, in a scratch
// folder holding links to assets/ and a copy of tests/data/docs/, as the reader would run it
// from the repository root (writing its outputs there).
TEST(Docs, EveryDurerCommandShownRunsAsShown) {
  int commands = 0;
  for (const fs::path& page : documentation_pages()) {
    std::vector<std::string> prose;
    std::vector<CodeBlock> blocks;
    split_page(read_file(page), prose, blocks);
    const fs::path sandbox = durer::testing::temporary_folder("docs");
    fs::create_symlink(kSource / "assets", sandbox / "assets");
    fs::create_directories(sandbox / "tests" / "data");
    fs::copy(kSource / "tests" / "data" / "docs", sandbox / "tests" / "data" / "docs", fs::copy_options::recursive);
    for (const CodeBlock& block : blocks) {
      if (block.info != "sh") continue;
      for (size_t k = 0; k < block.lines.size(); ++k) {
        const std::string command = trim_left(block.lines[k]);
        if (command.rfind("durer ", 0) != 0) continue;
        ++commands;
        SCOPED_TRACE(in_repository(page) + ":" + std::to_string(block.line + 1 + int(k)) + ": " + command);
        const auto r = durer::testing::run_durer_in("cd '" + sandbox.string() + "' && ", command.substr(6));
        EXPECT_EQ(r.exit_code, 0) << r.output;
      }
    }
    fs::remove_all(sandbox);
  }
  EXPECT_GE(commands, 8);
}

// `durer COMMAND --help`, with the path of the binary written as "durer".
std::string help_of(const std::string& command) {
  std::string out = durer::testing::run_durer_stdout(command + " --help").output;
  const std::string binary = DURER_BINARY;
  for (size_t at; (at = out.find(binary)) != std::string::npos;) out.replace(at, binary.size(), "durer");
  while (!out.empty() && out.back() == '\n') out.pop_back();
  return out;
}

// The subcommands `durer --help` lists.
std::vector<std::string> subcommands() {
  const std::vector<std::string> lines = lines_of(help_of(""));
  std::vector<std::string> names;
  bool listing = false;
  for (const std::string& line : lines) {
    if (line.rfind("Subcommands:", 0) == 0 || line.rfind("SUBCOMMANDS:", 0) == 0) {
      listing = true;
      continue;
    }
    if (!listing || line.empty()) continue;
    // CLI11 prints each subcommand's name unindented, its description and options indented.
    if (line[0] != ' ') names.push_back(line.substr(0, line.find(' ')));
  }
  return names;
}

TEST(Docs, UsageListsEveryCommandsHelpAsTheProgramPrintsIt) {
  const fs::path usage = kSource / "docs" / "usage.md";
  std::vector<std::string> lines = lines_of(read_file(usage));
  const bool update = std::getenv("DURER_UPDATE_DOCS") && std::string(std::getenv("DURER_UPDATE_DOCS")) == "1";
  const std::string marker = "<!-- durer-help: ";
  std::set<std::string> documented;
  std::vector<std::string> out;
  for (size_t i = 0; i < lines.size(); ++i) {
    out.push_back(lines[i]);
    if (lines[i].rfind(marker, 0) != 0) continue;
    const std::string name = lines[i].substr(marker.size(), lines[i].find(" -->") - marker.size());
    documented.insert(name);
    ASSERT_LT(i + 1, lines.size());
    ASSERT_EQ(lines[i + 1], "```") << "usage.md:" << i + 2 << ": a ``` block must follow " << lines[i];
    size_t end = i + 2;
    while (end < lines.size() && lines[end] != "```") ++end;
    ASSERT_LT(end, lines.size()) << "usage.md: unterminated block after " << lines[i];
    std::string shown;
    for (size_t k = i + 2; k < end; ++k) shown += lines[k] + (k + 1 < end ? "\n" : "");
    const std::string help = help_of(name);
    if (!update) {
      EXPECT_EQ(shown, help) << "docs/usage.md's block for " << name << " differs from durer " << name
                             << " --help; DURER_UPDATE_DOCS=1 build/bin/docs_test rewrites it";
    }
    out.push_back("```");
    for (const std::string& l : lines_of(help)) out.push_back(l);
    out.push_back("```");
    i = end;
  }
  const std::vector<std::string> names = subcommands();
  EXPECT_GE(names.size(), 5u);
  for (const std::string& name : names) EXPECT_TRUE(documented.count(name)) << "usage.md has no help block for " << name;
  if (update) {
    std::ofstream rewrite(usage, std::ios::binary);
    for (const std::string& l : out) rewrite << l << "\n";
  }
}

// What a text may not say: the numbers of rounds of work, sessions, waves or tracker issues,
// and commit hashes; history belongs in git.
const std::regex kHistory(R"(\b(session|sessions|wave|waves)\b|\b(issue|round|wave|session|pr)\s*#?[0-9]+\b|\bcommit [0-9a-f]{7,}\b|rounds? of work)",
                          std::regex::icase);

TEST(Docs, NoPageSpeaksOfTheHistoryOfTheWork) {
  for (const fs::path& page : documentation_pages()) {
    const std::vector<std::string> lines = lines_of(read_file(page));
    for (size_t i = 0; i < lines.size(); ++i) {
      std::smatch m;
      EXPECT_FALSE(std::regex_search(lines[i], m, kHistory)) << in_repository(page) << ":" << i + 1 << ": \"" << m.str() << "\"";
    }
  }
}

TEST(Docs, NoSourceFileNumbersRoundsOfWork) {
  const std::set<std::string> text = {".cpp", ".h", ".py", ".sh", ".md", ".txt", ".json", ".cmake", ".supp", ""};
  int files = 0;
  for (const char* dir : {"apps", "io", "renderer", "shading", "scripts", "tests", "assets/scenes", ".ci"}) {
    for (auto it = fs::recursive_directory_iterator(kSource / dir); it != fs::recursive_directory_iterator(); ++it) {
      const fs::path& p = it->path();
      // Third-party files keep their own words: the Khronos models' READMEs, fuzzing inputs.
      if (it->is_directory() && (p.filename() == "gltf" || p.filename() == "corpus" || p.filename() == "regressions" ||
                                 (p.filename() == "peers" && p.parent_path().filename() == "data"))) {
        it.disable_recursion_pending();
        continue;
      }
      if (!it->is_regular_file() || !text.count(p.extension().string()) || fs::file_size(p) > 1'000'000) continue;
      if (p.filename() == "docs_test.cpp") continue;  // it spells out the words it looks for
      ++files;
      const std::vector<std::string> lines = lines_of(read_file(p));
      for (size_t i = 0; i < lines.size(); ++i) {
        std::smatch m;
        EXPECT_FALSE(std::regex_search(lines[i], m, kHistory)) << in_repository(p) << ":" << i + 1 << ": \"" << m.str() << "\"";
      }
    }
  }
  for (const char* top : {"CMakeLists.txt", "README.md"}) {
    ++files;
    const std::vector<std::string> lines = lines_of(read_file(kSource / top));
    for (size_t i = 0; i < lines.size(); ++i) {
      std::smatch m;
      EXPECT_FALSE(std::regex_search(lines[i], m, kHistory)) << top << ":" << i + 1 << ": \"" << m.str() << "\"";
    }
  }
  EXPECT_GT(files, 100);
}

}  // namespace
