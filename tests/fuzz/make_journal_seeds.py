#!/usr/bin/python3
"""Journal seeds for the `journal` fuzz harness from a journal written by `roeopt sweep`.

    tests/fuzz/make_journal_seeds.py JOURNAL OUT_PREFIX [RECORDS]

Writes OUT_PREFIX-raw (mode byte 0, then the file after the magic, cut after RECORDS
records) and OUT_PREFIX-framed (mode byte 1, then each record's payload as
[u16 length][payload]: the harness recomputes the CRCs). See tests/fuzz/harnesses.hpp.
"""
import struct
import sys

path, prefix = sys.argv[1], sys.argv[2]
keep = int(sys.argv[3]) if len(sys.argv) > 3 else 4
data = open(path, "rb").read()
assert data[:7] == b"RSJRNL0", "not a roeopt journal"
at, payloads = 8, []
while at + 8 <= len(data) and len(payloads) < keep:
    length, _crc = struct.unpack_from("<II", data, at)
    payloads.append(data[at + 8:at + 8 + length])
    at += 8 + length
open(prefix + "-raw", "wb").write(b"\0" + data[8:at])
open(prefix + "-framed", "wb").write(b"\1" + b"".join(struct.pack("<H", len(p)) + p for p in payloads))
print(f"{len(payloads)} records, {at} bytes")
