// bioquad_schema_doc: the key tables of docs/scenarios.md, generated from the scenario schema
// (src/sim/scenario/include/bioquad/sim/schema_tables.hpp). Each table sits between `<!-- schema:NAME -->` and `<!--
// /schema -->`.
//   bioquad_schema_doc --check docs/scenarios.md   exit 1 (and say so) when the committed tables are stale
//   bioquad_schema_doc --write docs/scenarios.md   regenerate them in place
// Exit status: 0 done (or current), 1 stale, 2 usage or file error.
#include <bioquad/sim/schema.hpp>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

int main(int argc, char** argv) {
  if (argc != 3 || (std::strcmp(argv[1], "--check") != 0 && std::strcmp(argv[1], "--write") != 0)) {
    std::fprintf(stderr, "usage: bioquad_schema_doc --check|--write docs/scenarios.md\n");
    return 2;
  }
  const std::string path = argv[2];
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "bioquad_schema_doc: error: cannot read '%s'\n", path.c_str());
    return 2;
  }
  std::ostringstream text;
  text << in.rdbuf();
  std::string error;
  const std::optional<std::string> fresh = bioquad::sim::regenerate_key_tables(text.str(), &error);
  if (!fresh) {
    std::fprintf(stderr, "bioquad_schema_doc: error: %s: %s\n", path.c_str(), error.c_str());
    return 2;
  }
  if (std::strcmp(argv[1], "--check") == 0) {
    if (*fresh == text.str()) return 0;
    std::fprintf(stderr,
                 "bioquad_schema_doc: %s: the key tables differ from the schema; run "
                 "build/release/apps/bioquad_schema_doc --write %s\n",
                 path.c_str(), path.c_str());
    return 1;
  }
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << *fresh;
  if (!out.flush()) {
    std::fprintf(stderr, "bioquad_schema_doc: error: cannot write '%s'\n", path.c_str());
    return 2;
  }
  return 0;
}
