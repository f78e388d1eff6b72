// Tests of the flat `key: value` reader and the strict value conversions.
#include "e2dc/util/flat_yaml.h"

#include <gtest/gtest.h>
#include <stdlib.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

namespace e2dc {
namespace {

std::vector<KeyValue> parseOk(const std::string& text) {
  std::vector<KeyValue> out;
  std::string error;
  EXPECT_TRUE(parseFlatYaml(text, &out, &error)) << error;
  return out;
}

void expectParseError(const std::string& text, const std::string& word) {
  std::vector<KeyValue> out;
  std::string error;
  EXPECT_FALSE(parseFlatYaml(text, &out, &error)) << "accepted:\n" << text;
  EXPECT_NE(error.find(word), std::string::npos)
      << "error '" << error << "' lacks '" << word << "'";
}

TEST(FlatYaml, KeysValuesAndLineNumbers) {
  const std::string text =
      "# a comment line\n"          // 1
      "variant: e2dc\n"             // 2
      "\n"                          // 3
      "batch_size:   256   \n"      // 4
      "gamma: 0.99 # discount\n"    // 5
      "   # an indented comment\n"  // 6
      "---\n"                       // 7
      "target_entropy:\tauto\n"     // 8
      "empty:\n"                    // 9
      "url: a:b\n";                 // 10
  const std::vector<KeyValue> kv = parseOk(text);
  ASSERT_EQ(kv.size(), 6u);
  EXPECT_EQ(kv[0].key, "variant");
  EXPECT_EQ(kv[0].value, "e2dc");
  EXPECT_EQ(kv[0].line, 2);
  EXPECT_EQ(kv[1].key, "batch_size");
  EXPECT_EQ(kv[1].value, "256");
  EXPECT_EQ(kv[1].line, 4);
  EXPECT_EQ(kv[2].key, "gamma");
  EXPECT_EQ(kv[2].value, "0.99");
  EXPECT_EQ(kv[2].line, 5);
  EXPECT_EQ(kv[3].key, "target_entropy");
  EXPECT_EQ(kv[3].value, "auto");
  EXPECT_EQ(kv[3].line, 8);
  EXPECT_EQ(kv[4].key, "empty");
  EXPECT_EQ(kv[4].value, "");
  EXPECT_EQ(kv[5].key, "url");
  EXPECT_EQ(kv[5].value, "a:b");  // split at the first colon
  EXPECT_EQ(kv[5].line, 10);
}

TEST(FlatYaml, WindowsLineEndingsAndNoFinalNewline) {
  const std::vector<KeyValue> kv = parseOk("a: 1\r\nb: two\r\nc: 3");
  ASSERT_EQ(kv.size(), 3u);
  EXPECT_EQ(kv[0].value, "1");
  EXPECT_EQ(kv[1].value, "two");
  EXPECT_EQ(kv[2].value, "3");
  EXPECT_EQ(kv[2].line, 3);
}

TEST(FlatYaml, Quotes) {
  const std::vector<KeyValue> kv = parseOk(
      "a: \"quoted # not a comment\"\n"
      "b: 'single'  # a comment\n"
      "c: \"\"\n"
      "d: \"unbalanced\n"
      "e: 'x' 'y'\n");
  ASSERT_EQ(kv.size(), 5u);
  EXPECT_EQ(kv[0].value, "quoted # not a comment");
  EXPECT_EQ(kv[1].value, "single");
  EXPECT_EQ(kv[2].value, "");
  EXPECT_EQ(kv[3].value, "\"unbalanced");  // no closing quote: kept as is
  EXPECT_EQ(kv[4].value, "x' 'y");         // only one pair of outer quotes is removed
}

// Reveals bug: an apostrophe in an unquoted value switches the comment scanner into "quoted", so
// the trailing comment is kept in the value (src/util/flat_yaml.cpp:23-29). YAML reads
// `note: it's fine # c` as "it's fine".
TEST(FlatYaml, ApostropheInPlainValueDoesNotHideComment) {
  const std::vector<KeyValue> kv = parseOk("note: it's fine # a comment\n");
  ASSERT_EQ(kv.size(), 1u);
  EXPECT_EQ(kv[0].value, "it's fine");
}

TEST(FlatYaml, BadLinesNameTheLine) {
  expectParseError("a: 1\nnot a pair\n", "line 2");
  expectParseError("a: 1\nb: 2\n\n: no key\n", "line 4");
  expectParseError("- list item\n", "line 1");
  expectParseError("a: 1\nb: 2\njust_a_word\n", "expected 'key: value'");
}

TEST(FlatYaml, NestingIsRefused) {
  expectParseError("outer:\n  inner: 1\n", "line 2");
  expectParseError("outer:\n  inner: 1\n", "nested");
  expectParseError("a: 1\n\tb: 2\n", "line 2");
}

TEST(FlatYaml, ReadFromFile) {
  char name[] = "/tmp/e2dc_flat_yaml_XXXXXX";
  const int fd = mkstemp(name);
  ASSERT_GE(fd, 0);
  close(fd);
  {
    std::ofstream out(name);
    out << "# header\nhidden: 32\nbad line\n";
  }
  std::vector<KeyValue> kv;
  std::string error;
  EXPECT_FALSE(readFlatYaml(name, &kv, &error));
  EXPECT_NE(error.find(name), std::string::npos) << error;
  EXPECT_NE(error.find("line 3"), std::string::npos) << error;
  {
    std::ofstream out(name);
    out << "# header\nhidden: 32\n";
  }
  kv.clear();
  EXPECT_TRUE(readFlatYaml(name, &kv, &error)) << error;
  ASSERT_EQ(kv.size(), 1u);
  EXPECT_EQ(kv[0].key, "hidden");
  EXPECT_EQ(kv[0].value, "32");
  EXPECT_EQ(kv[0].line, 2);
  std::remove(name);
  EXPECT_FALSE(readFlatYaml(name, &kv, &error));
  EXPECT_NE(error.find("cannot read"), std::string::npos) << error;
}

TEST(ParseInt, AcceptsWholeIntegers) {
  long long v = -1;
  std::string error;
  EXPECT_TRUE(parseInt("k", "42", &v, &error));
  EXPECT_EQ(v, 42);
  EXPECT_TRUE(parseInt("k", "-7", &v, &error));
  EXPECT_EQ(v, -7);
  EXPECT_TRUE(parseInt("k", "0", &v, &error));
  EXPECT_EQ(v, 0);
  EXPECT_TRUE(parseInt("k", "1e6", &v, &error));  // YAML-style
  EXPECT_EQ(v, 1000000);
  EXPECT_TRUE(parseInt("k", "+5", &v, &error));
  EXPECT_EQ(v, 5);
}

TEST(ParseInt, RefusesEverythingElseNamingTheKey) {
  for (const char* s : {"", "1.5", "abc", "12abc", "3 ", "1e-3", "nan", "inf", "--1", "1e30"}) {
    long long v = 99;
    std::string error;
    EXPECT_FALSE(parseInt("batch_size", s, &v, &error)) << "'" << s << "'";
    EXPECT_EQ(v, 99) << "'" << s << "' changed the output";
    EXPECT_NE(error.find("batch_size"), std::string::npos) << error;
    EXPECT_NE(error.find("integer"), std::string::npos) << error;
  }
}

TEST(ParseDouble, StrictNumbers) {
  double d = 0;
  std::string error;
  EXPECT_TRUE(parseDouble("g", "0.99", &d, &error));
  EXPECT_DOUBLE_EQ(d, 0.99);
  EXPECT_TRUE(parseDouble("g", "-1e-3", &d, &error));
  EXPECT_DOUBLE_EQ(d, -1e-3);
  EXPECT_TRUE(parseDouble("g", "3", &d, &error));
  EXPECT_DOUBLE_EQ(d, 3.0);
  for (const char* s : {"", "abc", "0.5x", "1,5", "0.5 ", "1e999"}) {
    double v = 7;
    EXPECT_FALSE(parseDouble("gamma", s, &v, &error)) << "'" << s << "'";
    EXPECT_EQ(v, 7) << "'" << s << "'";
    EXPECT_NE(error.find("gamma"), std::string::npos) << error;
    EXPECT_NE(error.find("number"), std::string::npos) << error;
  }
}

TEST(ParseBool, OnlyTheListedSpellings) {
  bool b = false;
  std::string error;
  for (const char* s : {"true", "True", "1"}) {
    b = false;
    EXPECT_TRUE(parseBool("ucb", s, &b, &error)) << s;
    EXPECT_TRUE(b) << s;
  }
  for (const char* s : {"false", "False", "0"}) {
    b = true;
    EXPECT_TRUE(parseBool("ucb", s, &b, &error)) << s;
    EXPECT_FALSE(b) << s;
  }
  for (const char* s : {"", "yes", "TRUE", "2", "truee", " true", "on"}) {
    b = true;
    EXPECT_FALSE(parseBool("auto_alpha", s, &b, &error)) << "'" << s << "'";
    EXPECT_TRUE(b) << "'" << s << "' changed the output";
    EXPECT_NE(error.find("auto_alpha"), std::string::npos) << error;
  }
}

}  // namespace
}  // namespace e2dc
