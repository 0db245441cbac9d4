#!/usr/bin/env python3
"""Independent structural check of a video file (MP4 or GIF).

Written from the specifications (ISO/IEC 14496-12 ISO base media file format;
GIF89a), independent of levysim's code and of FFmpeg; standard library only.

MP4: walks the box tree (size, 64-bit largesize, size 0 = to end); in the
moov/trak whose mdia/hdlr is 'vide' reads tkhd display size (16.16, v0/v1),
mdhd timescale (v0/v1), stsd codec fourcc and coded size, stsz frame count
and sizes, stts duration (fps = frames / (duration / timescale)). Requires a
non-empty mdat holding at least the sum of sample sizes, and stts to cover
exactly the stsz sample count.
GIF: walks every block to the mandatory trailer 0x3B; each frame must lie
within the logical screen and its LZW data must decode to exactly w*h pixels
ending in End-of-Information. Frames = image descriptors; duration = sum of
Graphic Control Extension delays; reports a NETSCAPE2.0 loop extension.

Usage: video_check.py FILE [--frames N] [--size WxH] [--fps F]
Prints one JSON line of findings; exits 1 with a message on stderr on
malformed structure or any mismatch with the options (fps within 1%).
"""
import argparse, json, mmap, re, struct, sys  # noqa: E401 (stdlib only)


class Bad(Exception):
    """Malformed structure."""


def unpack(fmt, buf, off, end, what):
    if off < 0 or off + struct.calcsize(fmt) > end:
        raise Bad(f"{what}: too short / truncated (needs bytes up to "
                  f"offset {off + struct.calcsize(fmt)}, limit {end})")
    return struct.unpack_from(fmt, buf, off)


def boxes(buf, start, end):
    """Yield (type, payload_start, box_end) for each box in [start, end)."""
    pos = start
    while pos < end:
        if end - pos < 8:
            raise Bad(f"truncated box header at offset {pos}")
        size, typ = struct.unpack_from(">I4s", buf, pos)
        name = typ.decode("latin-1")
        hdr = 8
        if size == 1:
            size = unpack(">Q", buf, pos + 8, end, f"box '{name}' largesize")[0]
            hdr = 16
        elif size == 0:
            size = end - pos
        if name == "uuid":
            hdr += 16
        if size < hdr or pos + size > end:
            raise Bad(f"box '{name}' at offset {pos} has size {size}, "
                      f"but its container ends at {end}")
        yield name, pos + hdr, pos + size
        pos += size


def find(buf, start, end, name):
    for t, s, e in boxes(buf, start, end):
        if t == name:
            return s, e
    return None


def need(buf, rng, path):
    """Descend a '/'-separated path of boxes; raise if any is missing."""
    for name in path.split("/"):
        found = find(buf, rng[0], rng[1], name)
        if found is None:
            raise Bad(f"missing '{name}' box (looking for {path})")
        rng = found
    return rng


def check_mp4(buf):
    top = list(boxes(buf, 0, len(buf)))
    mdats = [(s, e) for t, s, e in top if t == "mdat"]
    if not mdats:
        raise Bad("no top-level 'mdat' box")
    mdat_payload = sum(e - s for s, e in mdats)
    if mdat_payload == 0:
        raise Bad("'mdat' box has an empty payload")
    moov = need(buf, (0, len(buf)), "moov")
    trak = None
    for t, s, e in boxes(buf, *moov):
        if t == "trak":
            hdlr = find(buf, s, e, "mdia") and need(buf, (s, e), "mdia/hdlr")
            if hdlr and buf[hdlr[0] + 8:hdlr[0] + 12] == b"vide":
                trak = (s, e)
                break
    if trak is None:
        raise Bad("no trak with mdia/hdlr handler_type 'vide'")

    s, e = need(buf, trak, "tkhd")
    ver = buf[s]
    w16, h16 = unpack(">II", buf, s + (88 if ver == 1 else 76), e, "tkhd")
    width, height = w16 / 65536, h16 / 65536
    width = int(width) if width.is_integer() else width
    height = int(height) if height.is_integer() else height

    s, e = need(buf, trak, "mdia/mdhd")
    timescale = unpack(">I", buf, s + (20 if buf[s] == 1 else 12), e, "mdhd")[0]
    if timescale == 0:
        raise Bad("mdhd timescale is 0")

    stbl = need(buf, trak, "mdia/minf/stbl")
    s, e = need(buf, stbl, "stsd")
    if unpack(">I", buf, s + 4, e, "stsd")[0] == 0:
        raise Bad("stsd has no sample entries")
    codec, es, ee = next(boxes(buf, s + 8, e))
    coded_w, coded_h = unpack(">HH", buf, es + 24, ee, f"sample entry '{codec}'")

    s, e = need(buf, stbl, "stsz")
    sample_size, frames = unpack(">II", buf, s + 4, e, "stsz")
    if sample_size:
        total_bytes = sample_size * frames
    else:
        if s + 12 + 4 * frames > e:
            raise Bad(f"stsz lists {frames} samples but is too short")
        total_bytes = sum(struct.unpack_from(f">{frames}I", buf, s + 12))
    if frames == 0:
        raise Bad("video track has 0 samples (fragmented MP4 is unsupported)")
    if total_bytes > mdat_payload:
        raise Bad(f"sample sizes sum to {total_bytes} bytes, more than the "
                  f"mdat payload of {mdat_payload} bytes")

    s, e = need(buf, stbl, "stts")
    n = unpack(">I", buf, s + 4, e, "stts")[0]
    if s + 8 + 8 * n > e:
        raise Bad(f"stts lists {n} entries but is too short")
    ent = struct.unpack_from(f">{2 * n}I", buf, s + 8)
    stts_count = sum(ent[0::2])
    duration = sum(c * d for c, d in zip(ent[0::2], ent[1::2]))
    if stts_count != frames:
        raise Bad(f"stts covers {stts_count} samples but stsz has {frames}")
    fps = frames / (duration / timescale) if duration else None
    return {"format": "mp4", "width": width, "height": height,
            "frames": frames, "fps": fps, "codec": codec,
            "coded_width": coded_w, "coded_height": coded_h,
            "timescale": timescale, "duration_s": duration / timescale}


def lzw_pixels(data, mcs, frame):
    """Count the pixels an LZW stream decodes to (tracking code lengths)."""
    clear, eoi = 1 << mcs, (1 << mcs) + 1
    lens = [1] * clear + [0] * (4096 - clear)
    size, nxt, prev, total = mcs + 1, eoi + 1, None, 0
    acc = bits = i = 0
    while True:
        while bits < size:
            if i >= len(data):
                raise Bad(f"frame {frame}: LZW data ends without the "
                          f"End-of-Information code")
            acc |= data[i] << bits
            bits += 8
            i += 1
        code = acc & ((1 << size) - 1)
        acc >>= size
        bits -= size
        if code == clear:
            size, nxt, prev = mcs + 1, eoi + 1, None
            continue
        if code == eoi:
            return total
        if prev is None:
            if code > clear:
                raise Bad(f"frame {frame}: LZW code {code} used before defined")
            total += 1
        else:
            if code < nxt:
                total += lens[code]
            elif code == nxt:
                total += lens[prev] + 1
            else:
                raise Bad(f"frame {frame}: LZW code {code} beyond table ({nxt})")
            if nxt < 4096:
                lens[nxt] = lens[prev] + 1
                nxt += 1
                if nxt == 1 << size and size < 12:
                    size += 1
        prev = code


def check_gif(buf):
    n = len(buf)

    def byte(pos, what):
        if pos >= n:
            raise Bad(f"truncated GIF: file ends while reading {what}")
        return buf[pos]

    def sub_blocks(pos, what):
        out = []
        while True:
            ln = byte(pos, what)
            if ln == 0:
                return out, pos + 1
            if pos + 1 + ln > n:
                raise Bad(f"truncated GIF: {what} sub-block runs past end")
            out.append(bytes(buf[pos + 1:pos + 1 + ln]))
            pos += 1 + ln

    W, H, packed = unpack("<HHB", buf, 6, n, "GIF logical screen descriptor")
    pos = 13 + ((3 << ((packed & 7) + 1)) if packed & 0x80 else 0)
    frames, delays, pending, loop, loop_count = 0, [], None, False, None
    while True:
        b = byte(pos, "next block (no trailer 0x3B)")
        pos += 1
        if b == 0x3B:
            break
        if b == 0x21:
            label = byte(pos, "extension label")
            blocks, pos = sub_blocks(pos + 1, f"extension 0x{label:02X}")
            if label == 0xF9:
                if not blocks or len(blocks[0]) != 4:
                    raise Bad("Graphic Control Extension is not 4 bytes")
                pending = struct.unpack_from("<H", blocks[0], 1)[0]
            elif label == 0xFF and blocks and blocks[0] == b"NETSCAPE2.0":
                loop = True
                if len(blocks) > 1 and len(blocks[1]) == 3 and blocks[1][0] == 1:
                    loop_count = struct.unpack_from("<H", blocks[1], 1)[0]
        elif b == 0x2C:
            x, y, w, h, p = unpack("<HHHHB", buf, pos, n, "image descriptor")
            frames += 1
            if w == 0 or h == 0 or x + w > W or y + h > H:
                raise Bad(f"frame {frames} rectangle {w}x{h}+{x}+{y} is empty "
                          f"or outside the {W}x{H} logical screen")
            pos += 9 + ((3 << ((p & 7) + 1)) if p & 0x80 else 0)
            mcs = byte(pos, "LZW minimum code size")
            if not 2 <= mcs <= 8:
                raise Bad(f"frame {frames}: LZW minimum code size {mcs} invalid")
            blocks, pos = sub_blocks(pos + 1, f"frame {frames} image data")
            got = lzw_pixels(b"".join(blocks), mcs, frames)
            if got != w * h:
                raise Bad(f"frame {frames}: LZW data decodes to {got} pixels, "
                          f"expected {w}x{h}={w * h}")
            delays.append(pending or 0)
            pending = None
        else:
            raise Bad(f"unknown GIF block introducer 0x{b:02X} at offset {pos - 1}")
    if frames == 0:
        raise Bad("GIF contains no image")
    cs = sum(delays)
    return {"format": "gif", "width": W, "height": H, "frames": frames,
            "fps": frames / (cs / 100) if cs else None, "loop": loop,
            "loop_count": loop_count, "duration_s": cs / 100}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("file")
    ap.add_argument("--frames", type=int)
    ap.add_argument("--size")
    ap.add_argument("--fps", type=float)
    a = ap.parse_args()
    try:
        with open(a.file, "rb") as f:
            head = f.read(8)
            if len(head) < 8:
                raise Bad("file too short to be a video")
            buf = mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ)
        if head[4:8] == b"ftyp":
            info = check_mp4(buf)
        elif head[:6] in (b"GIF87a", b"GIF89a"):
            info = check_gif(buf)
        else:
            raise Bad(f"unrecognised format (first bytes {head!r})")
    except (Bad, OSError, StopIteration) as e:
        print(f"video_check: {a.file}: malformed: {e or 'empty stsd'}",
              file=sys.stderr)
        return 1
    print(json.dumps(info))
    errs = []
    if a.frames is not None and info["frames"] != a.frames:
        errs.append(f"frames: found {info['frames']}, expected {a.frames}")
    if a.size:
        m = re.fullmatch(r"(\d+)x(\d+)", a.size)
        if not m:
            errs.append(f"--size {a.size!r} is not WxH")
        else:
            w, h = int(m[1]), int(m[2])
            if (info["width"], info["height"]) != (w, h):
                errs.append(f"size: found {info['width']}x{info['height']}, "
                            f"expected {w}x{h}")
            if info["format"] == "mp4":
                cw, ch = info["coded_width"], info["coded_height"]
                if not (w <= cw < w + 16 and h <= ch < h + 16):
                    errs.append(f"coded size {cw}x{ch} in sample entry is "
                                f"inconsistent with expected {w}x{h}")
                elif (cw, ch) != (w, h):
                    print(f"video_check: note: coded size {cw}x{ch} differs "
                          f"from display size {w}x{h}", file=sys.stderr)
    if a.fps is not None:
        fps = info["fps"]
        if fps is None or abs(fps - a.fps) > 0.01 * abs(a.fps):
            errs.append(f"fps: found {fps}, expected {a.fps} (within 1%)")
    for e in errs:
        print(f"video_check: {a.file}: mismatch: {e}", file=sys.stderr)
    return 1 if errs else 0


if __name__ == "__main__":
    sys.exit(main())
