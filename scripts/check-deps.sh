#!/usr/bin/env bash
# Fails when a build folder uses a Debian package that scripts/install-deps.sh
# does not install, so a missing install step shows up on a machine that
# happens to have the package (a green CI there hides it; see issue 6).
#
#   bash scripts/check-deps.sh [--deps-script FILE] [--cached] BUILD_DIR...
#
# It reads what the configure and the build recorded, never a list of its own:
#   - every CMake file the configure loaded (build.ninja's regeneration inputs)
#     and the files those package configs require to exist (their import
#     check lists: Debian's OpenImageIO config requires openimageio-tools'
#     binaries, for instance);
#   - the programs and libraries the configure found and the build runs
#     (CMakeCache FILEPATHs named in build.ninja's commands), the compilers
#     and the programs they run;
#   - every header the compiler read (ninja's dependency log);
#   - every file the linker read (each executable relinked with --trace);
#   - every shared library the built programs load at run time, OpenCL ICDs
#     included (LD_DEBUG), and the ICD registration that named them;
#   - the programs the tests run (ctest's test list).
# Each file is mapped to its package with dpkg -S. A package is accounted for
# when install-deps.sh lists it, or when it is a hard dependency (Depends or
# Pre-Depends, followed transitively) of a listed package: apt always installs
# those, with or without --no-install-recommends; or when it is Essential (on
# every Debian system). A dependency on alternatives ("a | b") or on a virtual
# name makes apt install one of them, not necessarily the one installed here,
# so it counts only for shared libraries loaded at run time (each alternative
# provides the same soname); for anything the build reads, list the package.
# Recommends never count: that is how openimageio-tools was missed. A file
# that no package owns fails too (installed by hand).
#
# --deps-script checks against another copy of install-deps.sh (the tests
# of this script use copies with a package removed); --cached reuses the
# files recorded in BUILD_DIR/check-deps.owners by an earlier run.
set -Eeuo pipefail
trap 'echo "check-deps: error: line $LINENO failed: $BASH_COMMAND" >&2' ERR
root="$(cd "$(dirname "$0")/.." && pwd)"
deps_script="$root/scripts/install-deps.sh"
cached=0
dirs=()
while [ $# -gt 0 ]; do
  case "$1" in
    --deps-script) deps_script="$2"; shift 2 ;;
    --cached) cached=1; shift ;;
    -*) echo "check-deps: unknown option $1 (expected --deps-script FILE, --cached or a build folder)" >&2; exit 2 ;;
    *) dirs+=("$(cd "$1" && pwd)"); shift ;;
  esac
done
if [ ${#dirs[@]} -eq 0 ]; then
  echo "check-deps: no build folder given (expected: check-deps.sh BUILD_DIR...)" >&2
  exit 2
fi

# Keeps absolute paths outside the source tree and the build folder.
outside() { grep -E '^/' | grep -v -e "^$root/" -e "^$1/" -e '^/tmp/' -e '^/proc/' || true; }

cmake_files() {
  ninja -C "$1" -t query build.ninja | sed -n 's/^ *| *\(\/.*\)$/\1/p'
}

# The files a CMake package config requires to exist. Generated configs name
# them relative to ${_IMPORT_PREFIX}, which the config computes by stepping
# up from its own location once per get_filename_component line.
import_check_files() {
  local file dir targets prefix ups i
  for file in "$@"; do
    grep -q '_cmake_import_check_files_for_\|_IMPORT_CHECK_FILES_FOR_' "$file" 2>/dev/null || continue
    dir="$(dirname "$file")"
    prefix=""
    for targets in "$dir"/*.cmake; do
      ups=$(grep -c 'get_filename_component(_IMPORT_PREFIX' "$targets" || true)
      if [ "$ups" -gt 0 ]; then
        prefix="$targets"
        for ((i = 0; i < ups; i++)); do prefix="$(dirname "$prefix")"; done
        [ "$prefix" = "/" ] && prefix=""
        break
      fi
    done
    awk '/list\(APPEND (_cmake_import_check_files_for_|_IMPORT_CHECK_FILES_FOR_)/' "$file" |
      { grep -o '"[^"]*"' || true; } | tr -d '"' | sed "s|\${_IMPORT_PREFIX}|$prefix|"
  done
}

# Compilers and the programs they run (the compiler proper, assembler, linker).
compiler_files() {
  local cache="$1/CMakeCache.txt" compiler prog
  for compiler in $(sed -n 's/^CMAKE_\(C\|CXX\)_COMPILER:[A-Z]*=//p' "$cache"); do
    compiler="$(command -v "$compiler" || echo "$compiler")"
    echo "$compiler"
    for prog in cc1 cc1plus as ld collect2; do
      "$compiler" -print-prog-name="$prog" 2>/dev/null | grep '^/' || true
    done
  done
}

# Programs and libraries the configure found that the build runs or links
# (it records others it never uses, such as objdump), and cmake, ctest and ninja,
# which the scripts run.
cache_files() {
  local commands path
  commands="$(ninja -C "$1" -t commands)"
  sed -n 's/^[A-Za-z0-9_]*:FILEPATH=\(\/.*\)$/\1/p' "$1/CMakeCache.txt" | while read -r path; do
    if grep -q -F -- "$path" <<<"$commands"; then echo "$path"; fi
  done
  sed -n 's/^CMAKE_\(COMMAND\|CTEST_COMMAND\):INTERNAL=//p; s/^CMAKE_MAKE_PROGRAM:FILEPATH=//p' "$1/CMakeCache.txt"
}

header_files() {
  ninja -C "$1" -t deps | awk '/^ +\// {print $1}'
}

executables() {
  ninja -C "$1" -t targets all | sed -n 's/^\([^:[]*\): C\(XX\)\?_EXECUTABLE_LINKER.*/\1/p' | sort -u
}

# Relinks each built executable to a scratch file with ld --trace, which
# prints every object, archive and shared library the link read (also those
# the compiler driver adds: start files, libgcc, sanitizer runtimes).
link_files() {
  local dir="$1" exe cmd scratch
  scratch="$(mktemp -d)"
  for exe in $(executables "$dir"); do
    [ -x "$dir/$exe" ] || continue
    cmd="$(ninja -C "$dir" -t commands "$exe" | tail -n 1)"
    local traced="${cmd/ -o $exe / -o $scratch/a.out -Wl,--trace }"
    if [ "$traced" = "$cmd" ]; then
      echo "check-deps: error: cannot find '-o $exe' in its link command: $cmd" >&2
      return 1
    fi
    cmd="$traced"
    if ! (cd "$dir" && bash -c "$cmd") >"$scratch/trace" 2>&1; then
      cat "$scratch/trace" >&2
      echo "check-deps: error: relinking $exe with --trace failed" >&2
      return 1
    fi
    sed -e 's/^-l[^ ]* (\(.*\))$/\1/' -e 's/^(\([^)]*\)).*/\1/' "$scratch/trace"
  done
  rm -rf "$scratch"
}

# Shared libraries the built programs load, dlopen()ed OpenCL ICDs included;
# plus the ICD files in /etc/OpenCL/vendors that named a loaded library.
runtime_files() {
  local dir="$1" exe args icd loaded
  loaded="$(mktemp)"
  for exe in $(executables "$dir"); do
    [ -x "$dir/$exe" ] || continue
    case "$(basename "$exe")" in
      dragonfire) args=(devices) ;;
      dragonfire_tests) args=(--gtest_list_tests) ;;
      dragonfire_bench) args=(--benchmark_list_tests) ;;
      dragonfire_fuzz_scene) args=("$root/scenes/campfire.json") ;;
      *) continue ;;
    esac
    (cd "$dir" && LD_DEBUG=files ASAN_OPTIONS=detect_leaks=0 "./$exe" "${args[@]}" 2>&1 >/dev/null) |
      sed -n 's/.*calling init: \(\/.*\)$/\1/p' >>"$loaded" || true
  done
  sort -u "$loaded"
  for icd in /etc/OpenCL/vendors/*.icd; do
    [ -f "$icd" ] || continue
    grep -q -F "/$(basename "$(head -n 1 "$icd")")" "$loaded" && echo "$icd"
  done
  rm -f "$loaded"
}

test_programs() {
  [ -f "$1/CTestTestfile.cmake" ] || return 0
  ctest --test-dir "$1" --show-only=json-v1 | tr -d '\n' | grep -o '"command" *: *\[ *"[^"]*"' | sed 's/.*"\([^"]*\)"$/\1/'
}

# "category<TAB>path" for every file the build folder uses.
collect() {
  local dir="$1"
  local loaded
  mapfile -t loaded < <(cmake_files "$dir" | outside "$dir")
  printf 'cmake\t%s\n' "${loaded[@]}"
  # Only those present: configure passed, so a missing one was not required.
  import_check_files "${loaded[@]}" | outside "$dir" | while read -r f; do [ ! -e "$f" ] || echo "$f"; done |
    sed 's/^/required by a CMake config\t/'
  { cache_files "$dir"; compiler_files "$dir"; } | outside "$dir" | sed 's/^/found by configure\t/'
  header_files "$dir" | outside "$dir" | sed 's/^/header\t/'
  link_files "$dir" | outside "$dir" | sed 's/^/linked\t/'
  runtime_files "$dir" | outside "$dir" | sed 's/^/loaded at run time\t/'
  test_programs "$dir" | outside "$dir" | sed 's/^/run by a test\t/'
}

# "packages<TAB>category<TAB>path" ("a,b" when several own it, "-" when none
# does). dpkg may know a path as given, normalized, with symlinks resolved,
# or across the merged /usr (Debian 12 records some files under /lib and
# /bin that are found as /usr/lib and /usr/bin, and the other way round).
owners() {
  local files="$1" tmp
  tmp="$(mktemp -d)"
  cut -f2 "$files" | sort -u >"$tmp/paths"
  xargs -a "$tmp/paths" -d '\n' realpath -m -s -- >"$tmp/normal"
  xargs -a "$tmp/paths" -d '\n' realpath -m -- >"$tmp/resolved"
  paste "$tmp/paths" "$tmp/paths" "$tmp/normal" "$tmp/resolved" | awk -F'\t' '
    function emit(path, v) {
      print path "\t" v
      if (v ~ /^\/usr\/(lib|lib64|bin|sbin)\//) print path "\t" substr(v, 5)
      else if (v ~ /^\/(lib|lib64|bin|sbin)\//) print path "\t/usr" v
    }
    { for (i = 2; i <= 4; i++) emit($1, $i) }' >"$tmp/pairs"
  # One dpkg call for all: "pkg[:arch][, pkg2[:arch]]: /path"; diversions are noise.
  cut -f2 "$tmp/pairs" | sort -u | xargs -d '\n' dpkg-query -S 2>/dev/null | grep -v '^diversion ' |
    sed -n 's/^\([^/]*\): \(\/.*\)$/\2\t\1/p' >"$tmp/db" || true
  awk -F'\t' -v OFS='\t' '
    FILENAME == ARGV[1] { gsub(/:[a-z0-9]+/, "", $2); gsub(/, /, ",", $2); owner[$1] = $2; next }
    FILENAME == ARGV[2] { if (!($1 in found) && ($2 in owner)) found[$1] = owner[$2]; next }
    { print (($2 in found) ? found[$2] : "-"), $1, $2 }' "$tmp/db" "$tmp/pairs" <(sort -u "$files")
  rm -rf "$tmp"
}

# Packages install-deps.sh lists, and everything apt installs with them.
mapfile -t listed < <(bash "$deps_script" --list)
if [ ${#listed[@]} -eq 0 ]; then
  echo "check-deps: $deps_script --list printed no package" >&2
  exit 2
fi
accounted="$(mktemp)"
used_packages="$(mktemp)"
trap 'rm -f "$accounted" "$used_packages"' EXIT
# "hard PACKAGE": listed, Essential, or reached through single-name hard
# dependencies of listed packages. "soft PACKAGE": also reached through an
# alternative ("a | b") or a virtual name: apt installs one of those, not
# necessarily the one installed here; that is accepted only for shared
# libraries loaded at run time, which every alternative provides by soname.
dpkg-query -W -f='${Package}\t${Essential}\t${Provides}\t${Pre-Depends}, ${Depends}\n' | awk -F'\t' -v listed="${listed[*]}" '
  function name_of(dep) { sub(/^ +/, "", dep); sub(/[ (].*/, "", dep); sub(/:.*/, "", dep); return dep }
  function closure(soft,    i, j, k, m, a, d, alts, p) {
    delete ok
    n = split(listed, queue, " ")
    for (i = 1; i <= n; i++) ok[queue[i]] = 1
    for (p in essential) { ok[p] = 1; queue[++n] = p }
    for (i = 1; i <= n; i++) {
      m = split(deps[queue[i]], d, ", *")
      for (j = 1; j <= m; j++) {
        if (d[j] ~ /\|/ && !soft) continue
        a = split(d[j], alts, "\\|")
        for (k = 1; k <= a; k++) {
          p = name_of(alts[k])
          if (p in installed) add(p)
          else if (soft && p in providers) { split(providers[p], prov, " "); for (q in prov) add(prov[q]) }
        }
      }
    }
  }
  function add(p) { if (p != "" && !(p in ok)) { ok[p] = 1; queue[++n] = p } }
  {
    installed[$1] = 1
    if ($2 == "yes") essential[$1] = 1
    c = split($3, pv, ", *")
    for (i = 1; i <= c; i++) if ((v = name_of(pv[i])) != "") providers[v] = providers[v] " " $1
    deps[$1] = $4
  }
  END {
    closure(0); for (p in ok) print "hard\t" p
    closure(1); for (p in ok) print "soft\t" p
  }' | sort -u >"$accounted"

status=0
for dir in "${dirs[@]}"; do
  if [ ! -f "$dir/build.ninja" ] || [ ! -f "$dir/CMakeCache.txt" ]; then
    echo "check-deps: $dir is not a configured Ninja build folder" >&2
    exit 2
  fi
  record="$dir/check-deps.owners"
  if [ "$cached" -eq 0 ] || [ ! -s "$record" ]; then
    collect "$dir" | awk -F'\t' 'NF == 2 && $2 != ""' >"$dir/check-deps.files"
    owners "$dir/check-deps.files" >"$record"
  fi
  cut -f1 "$record" | grep -v '^-$' | tr ',' '\n' >>"$used_packages" || true
  if unowned="$(awk -F'\t' '$1 == "-" { print "  " $3 " (" $2 ")" }' "$record")" && [ -n "$unowned" ]; then
    echo "check-deps: $dir uses files that no Debian package installed (installed by hand?):" >&2
    echo "$unowned" >&2
    status=1
  fi
  missing="$(awk -F'\t' -v ok="$accounted" '
    BEGIN { while ((getline line < ok) > 0) { split(line, f, "\t"); good[f[1], f[2]] = 1 } }
    $1 != "-" {
      kind = $2 == "loaded at run time" ? "soft" : "hard"
      n = split($1, pkgs, ",")
      for (i = 1; i <= n; i++) if ((kind, pkgs[i]) in good) next
      if (count[$1]++ < 3) print $1 "\t" $2 ": " $3
    }' "$record" | sort -s -t$'\t' -k1,1)"
  if [ -n "$missing" ]; then
    echo "check-deps: $dir uses packages that $deps_script does not install:" >&2
    echo "$missing" | awk -F'\t' '$1 != last { print "  " $1; last = $1 } { print "      " $2 }' >&2
    status=1
  fi
done

if [ "$status" -eq 0 ]; then
  unused="$(printf '%s\n' "${listed[@]}" | grep -v -x -F -f <(sort -u "$used_packages") | paste -s -d ' ' || true)"
  echo "check-deps: every package used by ${dirs[*]} is installed by $(basename "$deps_script")" \
    "($(sort -u "$used_packages" | wc -l) packages)${unused:+; listed but no recorded file is theirs: $unused}"
fi
exit "$status"
