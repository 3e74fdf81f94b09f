// Files are written whole or not at all (strata/atomic_file.h): every image,
// table and CSV the library and the CLI write goes through these two calls.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>

#include "strata/atomic_file.h"

namespace fs = std::filesystem;

namespace {

std::string read(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

// A fresh, empty folder per test.
fs::path scratch(const std::string& name) {
    const fs::path d = fs::temp_directory_path() / ("strata_atomic_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

std::size_t entries(const fs::path& d) { return std::size_t(std::distance(fs::directory_iterator(d), {})); }

TEST(AtomicFile, WritesAndReplacesWhole) {
    const fs::path d = scratch("replace");
    const std::string path = (d / "out.txt").string();
    strata::write_file_atomically(path, "first");
    EXPECT_EQ(read(path), "first");
    strata::write_file_atomically(path, std::string(1 << 20, 'x'));
    EXPECT_EQ(read(path), std::string(1 << 20, 'x'));
    EXPECT_EQ(entries(d), 1u) << "no temporary is left beside the file";
    fs::remove_all(d);
}

TEST(AtomicFile, AFailingWriterLeavesTheOldFileAndNoTemporary) {
    const fs::path d = scratch("fail");
    const std::string path = (d / "out.csv").string();
    strata::write_file_atomically(path, "old");
    EXPECT_THROW(strata::write_atomically(path,
                                          [](const std::string& tmp) {
                                              std::ofstream(tmp) << "half a fi";
                                              throw std::logic_error("the writer's own error");
                                          }),
                 std::logic_error);  // the writer's exception, unchanged
    EXPECT_EQ(read(path), "old");
    EXPECT_EQ(entries(d), 1u);
    fs::remove_all(d);
}

TEST(AtomicFile, AMissingFolderIsNamed) {
    const fs::path d = scratch("missing");
    const std::string path = (d / "no" / "such" / "folder.png").string();
    try {
        strata::write_file_atomically(path, "x");
        FAIL() << "expected an error";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("folder does not exist"), std::string::npos) << e.what();
    }
    EXPECT_EQ(entries(d), 0u);
    fs::remove_all(d);
}

TEST(AtomicFile, ARenameOntoAFolderFailsWithoutATrace) {
    const fs::path d = scratch("rename");
    fs::create_directories(d / "taken");
    fs::create_directories(d / "taken" / "inside");  // a non-empty folder cannot be replaced by a file
    EXPECT_THROW(strata::write_file_atomically((d / "taken").string(), "x"), std::runtime_error);
    EXPECT_TRUE(fs::is_directory(d / "taken"));
    EXPECT_EQ(entries(d), 1u);
    fs::remove_all(d);
}

}  // namespace
