#!/usr/bin/env bash
# Node and extension plugins, and the node test harness, depend on the node SDK
# (librgbdflow_node.so), never on the runtime (librgbdflow_graph.so): reads the NEEDED
# entries of every plugin in PLUGIN_DIR and of the harness in LIB_DIR and, recursively,
# of the libraries of this build (LIB_DIR) they need.
#   plugin_deps_test.sh PLUGIN_DIR LIB_DIR
set -uo pipefail
plugin_dir=$1
lib_dir=$2
needed() { readelf -d "$1" | sed -nE 's/.*\(NEEDED\).*\[(.*)\]/\1/p'; }
fail=0
count=0
harness=$lib_dir/librgbdflow_harness.so
[[ -f "$harness" ]] || { echo "no $harness"; exit 1; }
for plugin in "$plugin_dir"/rgbdflow_*.so "$harness"; do
  [[ -f "$plugin" ]] || continue
  [[ "$plugin" == "$harness" ]] || count=$((count + 1))
  seen=()
  todo=("$plugin")
  has_sdk=0
  while ((${#todo[@]} > 0)); do
    f=${todo[0]}
    todo=("${todo[@]:1}")
    for lib in $(needed "$f"); do
      [[ " ${seen[*]-} " == *" $lib "* ]] && continue
      seen+=("$lib")
      case "$lib" in
        librgbdflow_graph.so*)
          echo "$plugin: depends on the runtime ($lib, through $(basename "$f"))"
          fail=1
          ;;
        librgbdflow_node.so*) has_sdk=1 ;;
      esac
      [[ -f "$lib_dir/$lib" ]] && todo+=("$lib_dir/$lib")
    done
  done
  if ((has_sdk == 0)); then
    echo "$plugin: does not depend on the node SDK (librgbdflow_node.so)"
    fail=1
  fi
done
if ((count == 0)); then
  echo "no plugin in $plugin_dir"
  exit 1
fi
((fail == 0)) && echo "plugin_deps_test: $count plugins and the harness, none depends on librgbdflow_graph.so"
exit "$fail"
