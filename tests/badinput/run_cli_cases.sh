#!/usr/bin/env bash
# Runs the bad-input cases of cli_cases.tsv against the built programs and checks, per case, the
# exit code and that the expected line appears verbatim as one whole line of stderr.
#   usage: run_cli_cases.sh BIN_DIR [SOURCE_DIR] [TABLE]
# A case FAILs on any difference; a program missing from BIN_DIR makes its cases PENDING (listed,
# not failed); a "nobody" case is SKIPPED when not run as root. Exit status: 0 when nothing
# failed, 1 otherwise.
set -u
bin_dir=$(cd "${1:?usage: run_cli_cases.sh BIN_DIR [SOURCE_DIR] [TABLE]}" && pwd)
here=$(cd "$(dirname "$0")" && pwd)
src_dir=${2:-$(cd "$here/../.." && pwd)}
table=${3:-$here/cli_cases.tsv}

tmp=$(mktemp -d /tmp/hm_badinput_cli.XXXXXX)
holder_pid=
cleanup() {
  if [[ -n $holder_pid ]]; then kill "$holder_pid" 2>/dev/null; wait "$holder_pid" 2>/dev/null; fi
  [[ -n ${HM_KEEP_TMP:-} ]] && echo "kept $tmp" || rm -rf "$tmp"
}
trap cleanup EXIT
chmod 755 "$tmp"  # the "nobody" cases run in it

# ---- fixtures
keys=$'resolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n'
printf 'P5\n2 2\n255\n\xfe\xfe\xfe\xfe' > "$tmp/ok.pgm"
printf 'image: ok.pgm\n%sstart: [0.1, 0.1, 0]\n' "$keys" > "$tmp/ok.yaml"
printf 'image: gone.pgm\n%s' "$keys" > "$tmp/noimage.yaml"
{ printf 'P5\n4 4\n255\n'; head -c 10 /dev/zero; } > "$tmp/trunc.pgm"
printf 'image: trunc.pgm\n%s' "$keys" > "$tmp/trunc.yaml"
printf 'P5\n100000 100000\n255\n\0\0\0\0' > "$tmp/huge.pgm"
printf 'image: huge.pgm\n%s' "$keys" > "$tmp/huge.yaml"
printf 'image: [ok.pgm\n' > "$tmp/syntax.yaml"
printf 'image: ok.pgm\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n' \
  > "$tmp/nores.yaml"
printf 'image: ok.pgm\nresolution: 0.1\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n' \
  > "$tmp/noorigin.yaml"
printf '%s' "$keys" > "$tmp/noimagekey.yaml"
printf 'P5\n3 1\n255\n\xfe\x00\xfe' > "$tmp/wall.pgm"
printf 'image: wall.pgm\n%sstart: [0.15, 0.05, 0]\n' "$keys" > "$tmp/wall.yaml"
printf 'image: ok.pgm\n%sstart: [5.0, 0.05, 0]\n' "$keys" > "$tmp/outside.yaml"
printf 'image: ok.pgm\n%s' "$keys" > "$tmp/nostart.yaml"
printf 'name: r\ndrive: {wheel_diameter_m: -1}\nsonar: {mounts: [[0, 0, 0]]}\n' > "$tmp/badrobot.yaml"
: > "$tmp/mode000" && chmod 000 "$tmp/mode000"
bauds="1200, 2400, 4800, 9600, 19200, 38400, 57600, 115200, 230400, 460800, 500000, 576000, 921600, 1000000"

# Pseudo-terminals held by a helper: one locked (flock, as a running bridge holds its port), one
# root-owned with mode 0600, and one whose other end is a fake firmware that keeps sending a Hello
# with the right protocol version and schema hash 0xdeadbeef (framed as shared/README.md says:
# COBS(hdr0 seq payload crc16-ccitt-false-LE) 0x00).
python3 - "$tmp/ptys" "$src_dir/shared/include/hm/proto/messages.hpp" <<'PY' &
import fcntl, os, re, struct, sys, time
version = int(re.search(r"kProtocolVersion = (\d+);", open(sys.argv[2]).read()).group(1))
def crc16(data):
    crc = 0xFFFF
    for b in data:
        crc ^= b << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) & 0xFFFF if crc & 0x8000 else (crc << 1) & 0xFFFF
    return crc
def cobs(data):
    out, block = bytearray(), bytearray()
    for b in data:
        if b == 0:
            out += bytes([len(block) + 1]) + block
            block = bytearray()
        else:
            block.append(b)
    return bytes(out + bytes([len(block) + 1]) + block)
payload = struct.pack("<HIB12sHHHBBIBHB", version, 0xDEADBEEF, 1, b"fakefw", 96, 96, 50, 14, 8, 0, 0, 0, 0)
m1, s1 = os.openpty()
m2, s2 = os.openpty()
m3, s3 = os.openpty()
fcntl.flock(s1, fcntl.LOCK_EX | fcntl.LOCK_NB)
os.chmod(os.ttyname(s2), 0o600)
os.set_blocking(m3, False)
with open(sys.argv[1] + ".part", "w") as f:
    f.write("\n".join(os.ttyname(s) for s in (s1, s2, s3)) + "\n")
os.rename(sys.argv[1] + ".part", sys.argv[1])
seq = 0
while True:
    raw = bytes([(1 << 6) | 0x01, seq]) + payload
    raw += struct.pack("<H", crc16(raw))
    try:
        os.write(m3, b"\x00" + cobs(raw) + b"\x00")
        os.read(m3, 4096)  # drain what the bridge sends
    except (BlockingIOError, OSError):
        pass
    seq = (seq + 1) & 0xFF
    time.sleep(0.2)
PY
holder_pid=$!
for _ in $(seq 100); do [[ -f $tmp/ptys ]] && break; sleep 0.05; done
pty_busy=$(sed -n 1p "$tmp/ptys" 2>/dev/null)
pty_600=$(sed -n 2p "$tmp/ptys" 2>/dev/null)
pty_fake_fw=$(sed -n 3p "$tmp/ptys" 2>/dev/null)
# The bridge's schema hash, computed independently: FNV-1a 32 of kSchemaText's literal pieces.
schema_hash=$(python3 - "$src_dir/shared/include/hm/proto/messages.hpp" <<'PY'
import re, sys
text = open(sys.argv[1]).read()
body = text[text.index("constexpr char kSchemaText[] ="):]
body = body[:body.index('";') + 2]
s = "".join(re.findall(r'"((?:[^"\\]|\\.)*)"', body)).encode().decode("unicode_escape")
h = 2166136261
for c in s.encode():
    h = ((h ^ c) * 16777619) & 0xFFFFFFFF
print(f"{h:08x}")
PY
)

subst() {
  local s=$1
  s=${s//@TMP@/$tmp}
  s=${s//@SRC@/$src_dir}
  s=${s//@PTY_BUSY@/$pty_busy}
  s=${s//@PTY_600@/$pty_600}
  s=${s//@BAUDS@/$bauds}
  s=${s//@PTY_FAKE_FW@/$pty_fake_fw}
  s=${s//@SCHEMA_HASH@/$schema_hash}
  printf '%s' "$s"
}

pass=0 fail=0 pending=0 skipped=0
pending_list=()
while IFS=$'\t' read -r id prog user want_rc want_line args || [[ -n ${id:-} ]]; do
  [[ -z ${id:-} || $id == \#* ]] && continue
  exe=$bin_dir/$prog
  if [[ ! -x $exe ]]; then
    pending=$((pending + 1))
    pending_list+=("$id")
    echo "PENDING $id ($prog not built in $bin_dir)"
    continue
  fi
  runner=()
  if [[ $user == nobody ]]; then
    if [[ $(id -u) -ne 0 ]]; then
      skipped=$((skipped + 1))
      echo "SKIPPED $id (needs root to run as nobody)"
      continue
    fi
    runner=(setpriv --reuid=65534 --regid=65534 --clear-groups)
  fi
  want_line=$(subst "$want_line")
  read -r -a argv <<< "$(subst "${args:-}")"
  err_file=$tmp/stderr.$id
  (cd "$tmp" && exec timeout 30 "${runner[@]}" "$exe" "${argv[@]}") > /dev/null 2> "$err_file" < /dev/null
  rc=$?
  if [[ $rc == "$want_rc" ]] && grep -Fxq -- "$want_line" "$err_file"; then
    pass=$((pass + 1))
    echo "PASS    $id"
  else
    fail=$((fail + 1))
    echo "FAIL    $id: exit $rc (want $want_rc)"
    echo "        want line: $want_line"
    sed 's/^/        stderr:    /' "$err_file" | head -8
  fi
done < "$table"

echo "bad-input CLI cases: $pass passed, $fail failed, $pending pending, $skipped skipped"
if ((pending > 0)); then echo "pending (program not built): ${pending_list[*]}"; fi
((fail == 0))
