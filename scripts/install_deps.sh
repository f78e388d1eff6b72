#!/usr/bin/env bash
# Installs every system dependency of e2dc from Debian 12's own packages. Safe to re-run: it does
# nothing when all packages are already present.
set -euo pipefail
pkgs=(
  build-essential cmake clang-format git
  ros-core-dev catkin rosbash python3-rostest librostest-dev
  libtf2-dev libtf2-ros-dev python3-tf2-ros libtf2-geometry-msgs-dev
  ros-message-generation ros-message-runtime ros-std-msgs ros-geometry-msgs
  libmujoco-dev libqhull-dev libgl-dev libeigen3-dev libdnnl-dev libbox2d-dev
  libgtest-dev libbenchmark-dev
  python3-rospy python3-rosnode python3-numpy python3-matplotlib python3-yaml
  libssl-dev clang libfuzzer-14-dev libclang-rt-14-dev
  libdiagnostic-updater-dev libdiagnostic-msgs-dev python3-diagnostic-msgs ros-diagnostic-msgs
  libdynamic-reconfigure-config-init-mutex-dev python3-dynamic-reconfigure
  python3-rosbag librosbag-dev libsensor-msgs-dev python3-sensor-msgs ros-sensor-msgs
  slurm-wlm munge
  libvisualization-msgs-dev python3-visualization-msgs ros-visualization-msgs
  rviz xvfb imagemagick
)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#pkgs[@]} packages present"
  exit 0
fi
echo "install_deps: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO=sudo
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
