// SHA-256 against FIPS 180-4's published examples and against coreutils'
// sha256sum on every length around the padding boundaries.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "mnav/core/error.hpp"
#include "mnav/core/hash.hpp"
#include "mnav/core/rng.hpp"

TEST(Sha256, PublishedExamples) {
  EXPECT_EQ(mnav::sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(mnav::sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(mnav::sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(mnav::sha256_hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, FilesAgreeWithSha256sum) {
  // The oracle is coreutils' sha256sum. coreutils is an essential package
  // on Debian, so it is always there: its absence fails the test.
  ASSERT_EQ(std::system("command -v sha256sum >/dev/null 2>&1"), 0) << "coreutils' sha256sum (the oracle) is missing";
  namespace fs = std::filesystem;
  const fs::path f = fs::temp_directory_path() / ("mnav-sha-" + std::to_string(::getpid()));
  mnav::Rng rng(5, 0);
  for (std::size_t n : {0u, 1u, 55u, 56u, 57u, 63u, 64u, 65u, 119u, 120u, 127u, 128u, 129u, 65535u, 65536u, 200001u}) {
    std::string bytes(n, '\0');
    for (char& c : bytes) c = static_cast<char>(rng.below(256));
    std::ofstream(f, std::ios::binary) << bytes;
    FILE* p = ::popen(("sha256sum " + f.string()).c_str(), "r");
    ASSERT_NE(p, nullptr);
    char out[65] = {};
    ASSERT_EQ(std::fread(out, 1, 64, p), 64u);
    ::pclose(p);
    EXPECT_EQ(mnav::sha256_file(f.string()), std::string(out, 64)) << n;
    EXPECT_EQ(mnav::sha256_hex(bytes), std::string(out, 64)) << n;
  }
  fs::remove(f);
  EXPECT_THROW(mnav::sha256_file(f.string()), mnav::Error);
}
