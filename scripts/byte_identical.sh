#!/usr/bin/env bash
# Records the outputs of one `cavf` binary, or compares two recordings byte for byte with the
# wall times blanked out: a check that a refactoring changed no result. Slow (minutes); not run
# by CI.
#
#   scripts/byte_identical.sh record BIN DIR [COUNT] [COMPARE_COUNT]
#       `cavf run --out` for every built-in world on every backend, a COUNT-world campaign
#       (default 2000) and a COMPARE_COUNT-world comparison (default COUNT) on the default 2D
#       spec, into DIR.
#   scripts/byte_identical.sh diff DIR_A DIR_B
#       Compares the two recordings (exit 1 on a difference, listing the files).
set -euo pipefail

# Blanks the non-reproducible fields: wall times and the progress lines.
# Result lines (`*.jsonl`) are compared as sets: parallel workers append them in any order.
# The recording's own directory ($2) reads DIR.
normalize() {
  sed -E \
    -e "s#$2#DIR#g" \
    -e 's/"([a-z_]*wall[a-z_]*|[a-z_]*_s|[a-z_]*_ms)": *[-0-9.eE+]+/"\1": WALL/g' \
    -e '/wall|^split|elapsed|real-time/d' \
    "$1" | if [[ $1 == *.jsonl ]]; then LC_ALL=C sort; else cat; fi
}

case "${1:-}" in
  record)
    bin=$(realpath "$2"); dir=$3; count=${4:-2000}; ccount=${5:-$count}
    mkdir -p "$dir/run"
    worlds=$("$bin" worlds | awk '$1 != "" {print $1}')
    for w in $worlds; do
      for b in rapier ode euler; do
        "$bin" run "$w" --backend "$b" --out "$dir/run/$w-$b" >"$dir/run/$w-$b.stdout" 2>&1 \
          || echo "exit $?" >>"$dir/run/$w-$b.stdout"
      done
    done
    "$bin" campaign --count "$count" --out "$dir/campaign" >"$dir/campaign.stdout" 2>/dev/null \
      || echo "exit $?" >>"$dir/campaign.stdout"
    "$bin" compare --spec 2d --count "$ccount" --out "$dir/compare" >"$dir/compare.stdout" \
      2>/dev/null || echo "exit $?" >>"$dir/compare.stdout"
    ;;
  diff)
    a=$2; b=$3; bad=0
    while IFS= read -r f; do
      if [ ! -f "$b/$f" ]; then echo "only in $a: $f"; bad=1; continue; fi
      if ! cmp -s <(normalize "$a/$f" "$a") <(normalize "$b/$f" "$b"); then echo "differs: $f"; bad=1; fi
    done < <(cd "$a" && find . -type f | sort)
    while IFS= read -r f; do
      [ -f "$a/$f" ] || { echo "only in $b: $f"; bad=1; }
    done < <(cd "$b" && find . -type f | sort)
    [ $bad -eq 0 ] && echo "identical (wall times aside)"
    exit $bad
    ;;
  *) sed -n 2,12p "$0"; exit 2 ;;
esac
