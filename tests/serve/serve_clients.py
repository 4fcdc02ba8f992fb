"""Several clients share one state and see every frame; input is coalesced (never a queue of stale
frames), interactive frames are reduced-resolution JPEG, a PNG still follows when input stops; a
client closing mid-frame disturbs nobody; the engine's WebSocket sockets send without Nagle's
delay (TCP_NODELAY). Usage: serve_clients.py BRICKRAY DATA_DIR"""
import ctypes
import json
import os
import socket
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from serve_lib import Engine, check, finish, open_ws  # noqa: E402

exe = sys.argv[1]


def engine_nodelay(pid, peer_port):
    """TCP_NODELAY of the engine's socket whose peer is 127.0.0.1:peer_port (a duplicate of the
    engine's descriptor through pidfd_getfd, Linux 5.6+), or None when it cannot be read."""
    libc = ctypes.CDLL(None, use_errno=True)
    pidfd = os.pidfd_open(pid)
    try:
        for name in os.listdir('/proc/%d/fd' % pid):
            if not os.readlink('/proc/%d/fd/%s' % (pid, name)).startswith('socket:'):
                continue
            fd = libc.syscall(438, pidfd, int(name), 0)  # SYS_pidfd_getfd on x86-64 and arm64
            if fd < 0:
                return None
            s = socket.socket(fileno=fd)
            try:
                if s.type == socket.SOCK_STREAM and s.getpeername()[1:2] == (peer_port,):
                    return s.getsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY) != 0
            except OSError:
                pass
            finally:
                s.close()
    finally:
        os.close(pidfd)
    return None

# --target-ms 5: interactive frames must drop below full resolution to get near it.
e = Engine(exe, ['builtin:marschner-lobb:64', '--size', '320x240', '--target-ms', '5'])
try:
    a, b = open_ws(e), open_ws(e)
    ha, hb = a.recv_json('hello'), b.recv_json('hello')
    check('each client gets its own id and the same state',
          ha['clientId'] != hb['clientId'] and ha['state'] == hb['state'])
    # Nagle's algorithm would hold a frame written while the page has not acknowledged the state
    # echo before it, until the page's delayed ACK (up to 40 ms): measured 10 ms of the median
    # drag latency in the browser benchmark (docs/perf.md).
    nodelay = engine_nodelay(e.proc.pid, a.s.getsockname()[1])
    check('the engine\'s WebSocket socket has TCP_NODELAY', nodelay is True, nodelay)
    info = ha['info']
    check('hello carries the info of docs/serve.md',
          all(k in info for k in ['input', 'format', 'dims', 'spacing', 'origin', 'centering',
                                  'scalarType', 'range', 'variables', 'variable', 'timeSteps',
                                  'ranks', 'threads', 'compositors', 'colormaps', 'maxImage']) and
          info['dims'] == [64, 64, 64], info)
    st, _, body = e.get(e.url('/info.json'))
    check('/info.json is the same info', st == 200 and json.loads(body) == info)
    fa, _ = a.recv_frame(still=True)
    fb, _ = b.recv_frame(still=True)
    check('both clients receive the still', fa['width'] == 320 and fb['width'] == 320)

    # a drives: both see the new state (by a) and the frames of it
    a.send_json({'type': 'state', 'state': {'view': {'imageZoom': 1.7}}, 'interactive': False,
                 'seq': 7})
    sa, sb = a.recv_json('state'), b.recv_json('state')
    check('the state change reaches every client, naming who made it',
          sa['by'] == ha['clientId'] and sb['by'] == ha['clientId'] and
          sb['state']['view']['imageZoom'] == 1.7)
    fa, ia = a.recv_frame(still=True)
    fb, ib = b.recv_frame(still=True)
    check('every client receives the frame; seq is each client\'s own last input',
          fa['seq'] == 7 and fb['seq'] == 0 and ia == ib and ia[:4] == b'\x89PNG', (fa, fb))
    # b drives too
    b.send_json({'type': 'state', 'state': {'options': {'background': [0.1, 0.1, 0.1]}},
                 'seq': 3})
    check('any client may drive', a.recv_json('state')['by'] == hb['clientId'])
    a.recv_frame(still=True)
    b.recv_frame(still=True)

    # coalescing: 300 interactive inputs as fast as possible
    n = 300
    t0 = time.time()
    for i in range(1, n + 1):
        a.send_json({'type': 'state', 'state': {'view': {'viewNormal': [0.01 * i, 0, 1]}},
                     'interactive': True, 'seq': 100 + i})
    frames = []
    while True:
        h, img = a.recv_frame()
        frames.append((h, img))
        if h['still'] and h['lossless']:
            break
    still_after = time.time() - t0
    inter = [(h, img) for h, img in frames if not h['still']]
    preview = frames[-2][0] if len(frames) > 1 else {}
    check('a still comes first as a full-size JPEG preview, then as the lossless PNG, same seq',
          preview.get('still') and not preview['lossless'] and preview['format'] == 'jpeg' and
          frames[-2][1][:2] == b'\xff\xd8' and preview['width'] == 320 and
          preview['seq'] == frames[-1][0]['seq'] and frames[-1][0]['format'] == 'png' and
          frames[-1][1][:4] == b'\x89PNG', [(h['still'], h['format']) for h, _ in frames[-3:]])
    st, _, png = e.get(e.url('/still.png'))
    check('/still.png is that lossless still, byte for byte', st == 200 and png == frames[-1][1])
    seqs = [h['seq'] for h, _ in frames]
    check('%d inputs coalesced into %d frames, none stale (seqs never go back)' % (n, len(frames)),
          len(frames) <= n // 4 + 1 and seqs == sorted(seqs), seqs)
    check('the still includes the last input and comes after the interactive frames',
          frames[-1][0]['seq'] == 100 + n and frames[-1][0]['still'], frames[-1][0])
    check('interactive frames are JPEG at reduced resolution',
          inter and all(h['format'] == 'jpeg' and img[:2] == b'\xff\xd8' and h['width'] < 320
                        for h, img in inter), [(h['format'], h['width']) for h, _ in inter])
    check('frame headers carry the stats of docs/serve.md',
          all(k in frames[-1][0]['stats'] for k in ['render_s', 'composite_s', 'wait_s', 'frame_s',
                                                   'encode_s', 'bytes', 'ranks', 'threads',
                                                   'samples', 'rss_bytes', 'read_s']))
    print('      (%d inputs sent; still %.3f s after the first; %d interactive frames, widths %s)'
          % (n, still_after, len(inter), sorted(set(h['width'] for h, _ in inter))))
    # b saw frames too (it may have fewer: frames it was slow to read are replaced by newer ones)
    got = []
    while True:
        h, _ = b.recv_frame()
        got.append(h)
        if h['still'] and h['lossless']:
            break
    check('the other client receives the frames too, ending with the same still',
          got[-1]['width'] == 320 and got[-1]['seq'] == 3)

    # a client closing mid-frame disturbs nothing
    c = open_ws(e)
    c.recv_json('hello')
    c.send_json({'type': 'state', 'state': {'size': [640, 480]}, 'seq': 1})
    c.s.close()  # gone while its still renders
    b.send_json({'type': 'still'})
    h, img = b.recv_frame(still=True)
    check('a client gone mid-frame disturbs nobody', h['width'] == 640, h)
    st, _, png = e.get(e.url('/still.png'))
    check('/still.png after that', st == 200 and png[:4] == b'\x89PNG')
    # resetView: VisIt's default view, projection kept
    a.send_json({'type': 'state', 'state': {'view': {'perspective': False}}, 'seq': 500})
    a.recv_json('state')
    a.send_json({'type': 'resetView'})
    s = {}
    deadline = time.time() + 10  # states of the earlier changes may still be unread
    while time.time() < deadline and s.get('viewNormal') != [0, 0, 1]:
        s = a.recv_json('state', timeout=10)['state']['view']
    check('resetView: the default view, the projection kept',
          s['viewNormal'] == [0, 0, 1] and s['imageZoom'] == 1 and s['perspective'] is False, s)
    a.send_json({'type': 'histogram', 'bins': 64})
    h = a.recv_json('histogram')
    check('histogram: 64 bins that count every value once',
          len(h['counts']) == 64 and sum(h['counts']) == 64 ** 3 and h['lo'] < h['hi'], h['bins'])
    st, _, body = e.get(e.url('/histogram.json?bins=64'))
    check('/histogram.json is the same histogram', st == 200 and json.loads(body) == h)
    st, _, _ = e.get(e.url('/histogram.json?bins=0'))
    check('/histogram.json?bins=0: 400', st == 400, st)
    a.close()
    b.close()
finally:
    rc, took = e.stop()
    check('SIGTERM: exit 0 within 5 s', rc == 0 and took < 5, (rc, took))
    e.kill()
finish()
