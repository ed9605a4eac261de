#!/usr/bin/env bash
# Copyright 2026 The hypoid_ros Authors
# SPDX-License-Identifier: Apache-2.0
#
# Resolve every key of package.xml with the real rosdep against a rosdistro snapshot, for
# ROS 2 Jazzy on Ubuntu Noble, without touching the system or the network beyond PyPI:
#
#   bash tools/check_rosdep.sh /path/to/rosdistro     # a checkout or bare clone of
#                                                      # https://github.com/ros/rosdistro
#
# rosdep is installed into a throw-away virtual environment; its sources list and the
# distribution index point at the snapshot's files. Exit status: rosdep's (0: every key
# resolves). `rosdep install --simulate` prints what a real install would run (build, exec
# and test dependencies).
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
snapshot=${1:?usage: check_rosdep.sh ROSDISTRO_DIR}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

files=(rosdep/base.yaml rosdep/python.yaml jazzy/distribution.yaml index-v4.yaml)
if [ -f "$snapshot/rosdep/base.yaml" ]; then
  (cd "$snapshot" && tar cf - "${files[@]}") | tar xf - -C "$work"
else
  git --git-dir "$snapshot" archive HEAD "${files[@]}" | tar xf - -C "$work"
fi
# The distribution cache is a download; rosdep reads distribution.yaml itself without it.
sed -i '/distribution_cache:/d' "$work/index-v4.yaml"
mkdir -p "$work/sources" "$work/home" "$work/ws/src"
printf 'yaml file://%s/rosdep/base.yaml\nyaml file://%s/rosdep/python.yaml\n' \
  "$work" "$work" > "$work/sources/20-default.list"
cp "$here/package.xml" "$work/ws/src/"

python3 -m venv "$work/venv"
"$work/venv/bin/pip" install --quiet --disable-pip-version-check rosdep
export ROSDEP_SOURCE_PATH="$work/sources" ROSDISTRO_INDEX_URL="file://$work/index-v4.yaml" \
  ROS_HOME="$work/home" ROS_DISTRO=jazzy
"$work/venv/bin/rosdep" update --rosdistro jazzy > /dev/null
"$work/venv/bin/rosdep" install --simulate --from-paths "$work/ws/src" --ignore-src -y \
  --rosdistro jazzy --os ubuntu:noble -t buildtool -t build -t exec -t test
