#include "e2dc/util/ros_home.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

namespace e2dc {

bool makeFolders(const std::string& dir, std::string* error) {
  auto fail = [&](const std::string& what, int e) {
    if (error) *error = what + ": " + std::strerror(e);
    return false;
  };
  if (dir.empty()) return fail("cannot create a folder with an empty name", EINVAL);
  // Each prefix that ends before a '/', then the whole path.
  for (size_t end = dir.find('/', 1);; end = dir.find('/', end + 1)) {
    const std::string part = dir.substr(0, end);
    struct stat st;
    if (::stat(part.c_str(), &st) == 0) {
      if (!S_ISDIR(st.st_mode)) return fail("'" + part + "' is not a folder", ENOTDIR);
    } else if (errno != ENOENT) {
      return fail("cannot examine '" + part + "'", errno);
    } else if (::mkdir(part.c_str(), 0700) != 0 && errno != EEXIST) {
      return fail("cannot create '" + part + "'", errno);
    }
    if (end == std::string::npos) break;
  }
  return true;
}

bool rosHomeFrom(const char* rosHomeVar, const char* homeVar, std::string* path,
                 std::string* error) {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  std::string home, origin;
  if (rosHomeVar && *rosHomeVar) {
    home = rosHomeVar;
    origin = "ROS_HOME";
  } else if (homeVar && *homeVar) {
    home = homeVar;
    while (!home.empty() && home.back() == '/') home.pop_back();
    home += "/.ros";  // HOME=/ gives /.ros
    origin = "HOME";
  } else {
    return fail("no ROS home: neither ROS_HOME nor HOME is set");
  }
  if (home[0] != '/')
    return fail("the ROS home '" + home + "' (from " + origin + ") is not an absolute path");
  while (home.size() > 1 && home.back() == '/') home.pop_back();
  std::string why;
  if (!makeFolders(home, &why)) return fail("the ROS home (from " + origin + "): " + why);
  *path = home;
  return true;
}

bool rosHome(std::string* path, std::string* error) {
  return rosHomeFrom(std::getenv("ROS_HOME"), std::getenv("HOME"), path, error);
}

bool rosHomeFolder(const std::string& sub, std::string* path, std::string* error) {
  std::string home;
  if (!rosHome(&home, error)) return false;
  const std::string dir = home + "/" + sub;
  if (!makeFolders(dir, error)) return false;
  *path = dir;
  return true;
}

}  // namespace e2dc
