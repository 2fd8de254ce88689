# Sourced by the replay_log checks: usage BRIDGE SOURCE_DIR SHARED_DIR TMP_DIR, the dataset folder
# (exit 77, skipped, when ../shared does not hold it), a fresh TMP_DIR and check NAME STATUS.
# Usage: . common.sh "$@" DATASET MARKER_FILE
bridge=$1 src=$2 shared=$3 tmp=$4
data="$shared/cases/external/$5"
if [ ! -f "$data/$6" ]; then
  echo "SKIP: $data not present"
  exit 77
fi
rm -rf "$tmp" && mkdir -p "$tmp"
fail=0
check() { if [ "$2" = 0 ]; then echo "ok: $1"; else echo "FAIL: $1"; fail=1; fi; }
