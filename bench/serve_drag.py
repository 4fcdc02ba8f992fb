#!/usr/bin/env python3
"""Drives brickray serve as a drag does and measures the engine side of interaction: a client
sends interactive view changes at RATE Hz for SECONDS, then one final input; reported are frames
received per second while dragging, input-to-frame latency (median, p95: from sending input seq
to receiving the first frame that includes it), the still's latency after the final input, and
bytes and encode time per frame. The browser adds decode and paint on top (the viewer's own
bench). Usage:
  bench/serve_drag.py BRICKRAY [--ranks P] [--seconds S] [--rate HZ] [-- SERVE ARGS...]
e.g. bench/serve_drag.py build/release/brickray -- builtin:marschner-lobb:256 --size 1024x933"""
import argparse
import math
import os
import statistics
import sys
import threading
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'tests', 'serve'))
from serve_lib import Engine, open_ws  # noqa: E402

p = argparse.ArgumentParser()
p.add_argument('exe')
p.add_argument('--ranks', type=int, default=1)
p.add_argument('--seconds', type=float, default=10)
p.add_argument('--rate', type=float, default=60)
argv = sys.argv[1:]
cut = argv.index('--') if '--' in argv else len(argv)
a = p.parse_args(argv[:cut])
a.serve = argv[cut + 1:] or ['builtin:marschner-lobb:256', '--size', '1024x933']

e = Engine(a.exe, a.serve, ranks=a.ranks, timeout=600)
ws = open_ws(e)
ws.recv_json('hello')
ws.recv_frame(still=True)
sent = {}
frames = []


def reader():
    try:
        while True:
            h, img = ws.recv_frame(timeout=1e9)
            frames.append((time.time(), h, len(img)))
    except (OSError, ConnectionError):
        pass


threading.Thread(target=reader, daemon=True).start()
t0 = time.time()
seq = 0
while time.time() - t0 < a.seconds:
    seq += 1
    ang = 2 * math.pi * (time.time() - t0) / 4  # a full turn in 4 s
    sent[seq] = time.time()
    ws.send_json({'type': 'state', 'state': {'view': {'viewNormal': [math.sin(ang), 0.3,
                                                                     math.cos(ang)]}},
                  'interactive': True, 'seq': seq})
    time.sleep(max(0.0, t0 + seq / a.rate - time.time()))
drag_end = time.time()
seq += 1
sent[seq] = time.time()
ws.send_json({'type': 'state', 'state': {'view': {'viewUp': [0, 1, 0.001]}}, 'interactive': False,
              'seq': seq})
while not frames or not (frames[-1][1]['still'] and frames[-1][1]['lossless'] and frames[-1][1]['seq'] == seq):
    time.sleep(0.005)
    if time.time() - drag_end > 60:
        break
drag = [(t, h, n) for t, h, n in frames if not h['still'] and t <= drag_end]
lat, seen = [], set()
for t, h, _ in frames:
    if h['seq'] in sent and h['seq'] not in seen:
        seen.add(h['seq'])
        lat.append(t - sent[h['seq']])
final = frames[-1]
ms = [x * 1000 for x in lat]
q = statistics.quantiles(ms, n=20) if len(ms) > 1 else ms * 19
print('engine            %s, ranks %d, %s' % (' '.join(a.serve), a.ranks,
                                             'threads %d' % final[1]['stats']['threads']))
print('dragging          %.1f s, %d inputs, %.1f frames/s received (interactive)'
      % (a.seconds, seq - 1, len(drag) / a.seconds))
print('latency           median %.1f ms, p95 %.1f ms (input sent -> first frame including it)'
      % (statistics.median(ms), q[18]))
print('interactive       scale %.2f..%.2f, frame %.1f ms mean, encode %.1f ms mean, %.0f bytes mean'
      % (min(h['stats']['scale'] for _, h, _ in drag), max(h['stats']['scale'] for _, h, _ in drag),
         1000 * statistics.mean(h['stats']['frame_s'] for _, h, _ in drag),
         1000 * statistics.mean(h['stats']['encode_s'] for _, h, _ in drag),
         statistics.mean(n for _, _, n in drag)))
print('still             %.1f ms after the final input (frame %.1f ms, PNG encode %.1f ms, %d bytes)'
      % (1000 * (final[0] - sent[seq]), 1000 * final[1]['stats']['frame_s'],
         1000 * final[1]['stats']['encode_s'], final[2]))
ws.close()
e.stop()
e.kill()
