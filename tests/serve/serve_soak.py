"""Soak: 10,000 control messages (interactive and final states, histograms, stills, resets and
malformed ones) from clients that come and go, with HTTP requests between. After a warm-up of
1,000 the engine's RSS must grow by less than 10 MiB, and once the clients are gone it must hold no
more file descriptors than before. Usage: serve_soak.py BRICKRAY DATA_DIR"""
import os
import random
import sys
import threading
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from serve_lib import Engine, check, fd_count, finish, open_ws, rss_bytes  # noqa: E402

exe = sys.argv[1]
e = Engine(exe, ['builtin:marschner-lobb:64', '--size', '256x200', '--target-ms', '20'])
pid = e.proc.pid
rng = random.Random(9)
counts = {'frames': 0, 'text': 0}


def drain(ws, stop):
    """Reads everything the engine sends until the socket closes (a client that reads)."""
    try:
        while not stop.is_set():
            op, _ = ws.recv()
            counts['frames' if op == 2 else 'text'] += 1
            if op == 8:
                return
    except (OSError, ConnectionError):
        pass


def message(i):
    r = rng.random()
    if r < 0.6:
        return ('{"type":"state","state":{"view":{"viewNormal":[%f,%f,1]}},"interactive":true,'
                '"seq":%d}' % (rng.uniform(-2, 2), rng.uniform(-2, 2), i))
    if r < 0.7:
        return ('{"type":"state","state":{"transfer":{"opacity":"ramp:%.3f,0.9,0.4"},'
                '"options":{"samplingRate":%.2f}},"interactive":false,"seq":%d}'
                % (rng.uniform(0, 0.5), rng.uniform(0.5, 2), i))
    if r < 0.8:
        return '{"type":"histogram","bins":%d}' % rng.choice([16, 64, 256, 1024])
    if r < 0.85:
        return '{"type":"still"}'
    if r < 0.88:
        return '{"type":"resetView"}'
    return rng.choice(['nonsense', '{"type":"state","state":{"size":[1,99999]}}', '{"type":7}',
                       '{"type":"state","state":{"transfer":{"opacity":"bad"}}}'])


def run(n, base):
    """n messages over clients that reconnect every 500 messages, with HTTP between."""
    sent = 0
    while sent < n:
        ws = open_ws(e)
        stop = threading.Event()
        t = threading.Thread(target=drain, args=(ws, stop), daemon=True)
        t.start()
        for _ in range(min(500, n - sent)):
            ws.send(message(base + sent))
            sent += 1
            if sent % 100 == 0:
                e.get(e.url(rng.choice(['/state.json', '/info.json', '/histogram.json?bins=32',
                                        '/', '/nope', '/../x'])))
            if sent % 50 == 0:
                time.sleep(0.02)  # let frames render between bursts, as a user's drag does
        ws.send('{"type":"still"}')
        time.sleep(0.3)
        stop.set()
        ws.close()
        t.join(5)


try:
    time.sleep(0.5)
    run(1000, 0)  # warm-up: buffers of every size, the caches, the allocator's arenas
    time.sleep(1)
    rss0 = rss_bytes(pid)
    fds0 = fd_count(pid)  # after the warm-up too: what the engine opens once is no leak
    t0 = time.time()
    run(10000, 1000)
    took = time.time() - t0
    time.sleep(1.5)
    st, _, _ = e.get(e.url('/state.json'))
    rss1 = rss_bytes(pid)
    # The engine closes the last request's socket as it answers; give that a moment (a leak of
    # one descriptor a connection would show 20 to 120 here: 20 sockets and 100 requests).
    fds1 = fd_count(pid)
    for _ in range(30):
        if fds1 <= fds0:
            break
        time.sleep(0.1)
        fds1 = fd_count(pid)
    growth = (rss1 - rss0) / 2 ** 20
    print('      10,000 messages in %.1f s; %d frames and %d text messages received; RSS %.1f -> '
          '%.1f MiB; fds %d -> %d' % (took, counts['frames'], counts['text'], rss0 / 2 ** 20,
                                      rss1 / 2 ** 20, fds0, fds1))
    check('the engine still serves after the soak', st == 200, st)
    check('RSS grew by less than 10 MiB over 10,000 messages (%.2f MiB)' % growth, growth < 10)
    check('no file descriptor leaked (%d before, %d after)' % (fds0, fds1), fds1 <= fds0,
          sorted(os.readlink('/proc/%d/fd/%s' % (pid, f)) for f in os.listdir('/proc/%d/fd' % pid)))
finally:
    rc, took = e.stop()
    check('SIGTERM: exit 0 within 5 s', rc == 0 and took < 5, (rc, took))
    e.kill()
finish()
