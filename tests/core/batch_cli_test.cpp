// The CLI's --stdin batch mode: one JSON answer per line in input order; a
// malformed line is answered by an error object naming it while the other
// lines are answered as if it were well-formed (same seeds by position), and
// the exit code is 2 when any line failed.
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/cli_capture.h"

namespace strata::test {
namespace {

const std::string kMaterial = "'" STRATA_SOURCE_DIR "/examples/materials/translucent-sheet.json'";

std::vector<nlohmann::json> lines_of(const std::string& out) {
    std::vector<nlohmann::json> v;
    std::size_t start = 0;
    for (std::size_t end; (end = out.find('\n', start)) != std::string::npos; start = end + 1)
        v.push_back(nlohmann::json::parse(out.substr(start, end - start)));
    return v;
}

std::string input_file(const std::string& name, const std::string& text) {
    const std::string path = ::testing::TempDir() + "/" + name;
    std::ofstream(path) << text;
    return "'" + path + "'";
}

TEST(BatchCli, MalformedLinesGetErrorObjectsAndTheRestGoesOn) {
    const std::string good = "30 0 45 180\n20 10 150 0\n60 0 20 90\n# a comment\n\n10 0 80 30\n";
    const std::string bad = "30 0 45 180\nthirty 10 150 0\n60 0 20 90\n# a comment\n\n10 0 80 30 7\n";
    for (const char* command : {"eval", "pdf"}) {
        const std::string extra = std::string(command) == "eval" ? " --batch-samples 64 --seed 3" : "";
        const CliOutput ok = run_cli(std::string(command) + " " + kMaterial + " --stdin" + extra + " < " +
                                     input_file("good.txt", good));
        const CliOutput mixed = run_cli(std::string(command) + " " + kMaterial + " --stdin" + extra + " < " +
                                        input_file("bad.txt", bad) + " 2>/dev/null");
        EXPECT_EQ(ok.exit_code(), 0) << command;
        EXPECT_EQ(mixed.exit_code(), 2) << command;
        const auto a = lines_of(ok.out), b = lines_of(mixed.out);
        ASSERT_EQ(a.size(), 4u) << command;
        ASSERT_EQ(b.size(), 4u) << command;
        // Lines 1 and 3 are answered exactly as in the clean batch.
        for (int i : {0, 2}) {
            EXPECT_FALSE(b[i].contains("error")) << command << " " << i;
            EXPECT_EQ(b[i].contains("value") ? b[i]["value"] : b[i]["pdf"],
                      a[i].contains("value") ? a[i]["value"] : a[i]["pdf"])
                << command << " " << i;
        }
        // Lines 2 and 6 (the file's numbering) name their fault.
        EXPECT_EQ(b[1]["line"], 2);
        EXPECT_NE(b[1]["error"].get<std::string>().find("--stdin line 2 theta_i"), std::string::npos) << b[1];
        EXPECT_EQ(b[3]["line"], 6);
        EXPECT_NE(b[3]["error"].get<std::string>().find("expected 4 angles"), std::string::npos) << b[3];
    }
}

}  // namespace
}  // namespace strata::test
