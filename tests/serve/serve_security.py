"""brickray serve refuses what docs/serve.md refuses, and goes on serving: no token, a wrong token,
a wrong Origin, traversal out of the viewer folder, oversized and malformed requests and messages,
a stalled half request, too many connections. Usage: serve_security.py BRICKRAY DATA_DIR"""
import os
import socket
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from serve_lib import Engine, WebSocket, check, finish, open_ws  # noqa: E402

exe = sys.argv[1]
tmp = tempfile.mkdtemp(prefix='brickray-serve-')
# A viewer folder of our own, with a symlink pointing out of it and a secret beside it.
viewer = os.path.join(tmp, 'viewer')
os.makedirs(os.path.join(viewer, 'js'))
open(os.path.join(viewer, 'index.html'), 'w').write('<!doctype html><p>viewer</p>')
open(os.path.join(viewer, 'js', 'app.js'), 'w').write('export const x = 1;')
open(os.path.join(tmp, 'secret.txt'), 'w').write('SECRET')
os.symlink(os.path.join(tmp, 'secret.txt'), os.path.join(viewer, 'out.txt'))
os.symlink(tmp, os.path.join(viewer, 'up'))
os.symlink('index.html', os.path.join(viewer, 'in.html'))  # a link that stays inside is fine

# --- refusals at start: one line on stderr, exit 2
import subprocess  # noqa: E402
for args, why in [(['--out', 'a.png'], 'out'), (['--bind', 'nonsense'], 'bind'),
                  (['--port', '70000'], 'port'), (['--size', '9000x10'], 'size'),
                  (['--viewer', os.path.join(tmp, 'nope')], 'viewer')]:
    r = subprocess.run([exe, 'serve', 'builtin:marschner-lobb:8'] + args, capture_output=True,
                       text=True, timeout=60)
    check('serve %s: refused in one line, exit 2' % ' '.join(args),
          r.returncode == 2 and r.stderr.count('\n') == 1 and why in r.stderr, (r.returncode, r.stderr))
# Any other bind than loopback warns, and the URL line names this host.
w = Engine(exe, ['builtin:marschner-lobb:8', '--bind', '0.0.0.0'])
rc, _ = w.stop()
err = w.proc.stderr.read().decode()
check('--bind 0.0.0.0 warns in one line and the URL names the host',
      rc == 0 and 'warning' in err and err.count('\n') == 1 and w.host == socket.gethostname(),
      (rc, err, w.line))
w.kill()
busy = socket.socket()
busy.bind(('127.0.0.1', 0))
busy.listen()
r = subprocess.run([exe, 'serve', 'builtin:marschner-lobb:8', '--port', str(busy.getsockname()[1])],
                   capture_output=True, text=True, timeout=60)
check('a port in use: refused in one line, exit 2',
      r.returncode == 2 and 'cannot listen' in r.stderr and r.stderr.count('\n') == 1, r.stderr)
busy.close()

e = Engine(exe, ['builtin:marschner-lobb:32', '--size', '64x48', '--viewer', viewer])
T = e.token
try:
    check('the URL line names loopback and a 64-hex-digit token',
          e.host == '127.0.0.1' and len(T) == 64, e.line)

    def serves(name):
        st, _, body = e.get(e.url('/state.json'))
        check(name + ': the engine still serves', st == 200 and b'"view"' in body, st)

    # --- the token
    for path in ['/', '/index.html', '/state.json', '/still.png', '/info.json', '/histogram.json',
                 '/nonexistent', '/../secret.txt']:
        st, _, body = e.get(path)
        check('no token on %s: 401 with one line' % path,
              st == 401 and body.count(b'\n') == 1 and b'SECRET' not in body, (st, body[:80]))
        st, _, body = e.get(path + '?token=' + 'f' * 64)
        check('a wrong token on %s: 403 with one line' % path,
              st == 403 and body.count(b'\n') == 1 and b'PNG' not in body and b'view' not in body,
              (st, body[:80]))
    st, _, _ = e.get('/state.json?token=' + T[:-1])
    check('a token one digit short: 403', st == 403, st)
    st, _, _ = e.get('/state.json?token=' + T + '0')
    check('a token one digit long: 403', st == 403, st)
    st, h, body = e.get(e.url('/'))
    cookie = h.get('set-cookie', '')
    check('the right token: 200 and the viewer page', st == 200 and b'viewer' in body, st)
    check('the cookie is HttpOnly, SameSite=Strict, Path=/',
          cookie.startswith('brickray_token=' + T) and 'HttpOnly' in cookie and
          'SameSite=Strict' in cookie and 'Path=/' in cookie, cookie)
    st, _, body = e.get('/state.json', headers={'Cookie': 'brickray_token=' + T})
    check('the cookie alone lets in', st == 200 and b'"view"' in body, st)
    st, _, _ = e.get('/state.json', headers={'Cookie': 'a=b; brickray_token=' + 'e' * 64})
    check('a wrong cookie: 403', st == 403, st)
    st, _, _ = e.get(e.url('/state.json'), headers={'Cookie': 'brickray_token=' + 'e' * 64})
    check('the URL token wins over an old cookie', st == 200, st)
    st, h, _ = e.get(e.url('/state.json'))
    check('no Referer leaves the page', h.get('referrer-policy') == 'no-referrer', h)

    # --- static files confined to the viewer folder
    for path in ['/../secret.txt', '/%2e%2e/secret.txt', '/%2E%2E/secret.txt', '/js/../../secret.txt',
                 '/js/%2e%2e/%2e%2e/secret.txt', '/..%2fsecret.txt', '/%2e%2e%2fsecret.txt',
                 '//etc/passwd', '/%2fetc/passwd', '/etc/passwd', '/..\\secret.txt',
                 '/js%5c..%5c..%5csecret.txt', '/index.html%00.png', '/out.txt', '/up/secret.txt',
                 '/%zz', '/js/', '/js', '/ws']:
        st, _, body = e.get(e.url(path))
        check('traversal %s: 404' % path, st in (404, 400) and b'SECRET' not in body and
              b'root:' not in body, (st, body[:60]))
    st, h, body = e.get(e.url('/js/app.js'))
    check('a viewer file in a subfolder: 200 text/javascript',
          st == 200 and h.get('content-type', '').startswith('text/javascript'), (st, h))
    st, _, body = e.get(e.url('/in.html'))
    check('a link that stays inside the folder: 200', st == 200 and b'viewer' in body, st)
    st, _, body = e.get(e.url('/state.json'), method='POST')
    check('POST: 405', st == 405, st)
    serves('after traversal')

    # --- request limits
    st, _, _ = e.get(e.url('/state.json'), headers={'X-Big': 'a' * 20000})
    check('headers over 16 KiB: 431', st == 431, st)
    st, _, _ = e.get('', raw=b'GARBAGE\r\n\r\n')
    check('a malformed request line: 400 or closed', st in (0, 400), st)
    st, _, _ = e.get('', raw=b'GET http://evil/state.json?token=' + T.encode() +
                     b' HTTP/1.1\r\nHost: x\r\n\r\n')
    check('an absolute-form target: 400', st == 400, st)
    serves('after oversized and malformed requests')

    # --- a stalled half request blocks nobody
    stalled = socket.create_connection(('127.0.0.1', e.port))
    t_stall = time.time()
    stalled.sendall(b'GET /state.json?token=' + T.encode() + b' HTTP/1.1\r\nHost: 127.0.0.1\r\nX-A: ')
    t0 = time.time()
    st, _, _ = e.get(e.url('/state.json'))
    check('a stalled half request does not block another client', st == 200 and time.time() - t0 < 2,
          (st, time.time() - t0))
    ws = open_ws(e)
    check('nor a WebSocket client', ws.status == 101 and ws.recv_json('hello')['type'] == 'hello')
    ws.close()
    stalled.settimeout(15)
    try:
        dropped = stalled.recv(100) == b''
    except ConnectionResetError:
        dropped = True
    except socket.timeout:
        dropped = False
    check('the stalled request is dropped after about 10 s',
          dropped and 9 < time.time() - t_stall < 13, time.time() - t_stall)
    stalled.close()

    # --- the WebSocket upgrade: token and Origin
    ws = WebSocket(e.port, '/ws', origin='http://127.0.0.1:%d' % e.port)
    check('WebSocket without a token: 401', ws.status == 401, ws.status)
    ws = WebSocket(e.port, '/ws?token=' + 'a' * 64, origin='http://127.0.0.1:%d' % e.port)
    check('WebSocket with a wrong token: 403', ws.status == 403, ws.status)
    for origin in ['http://evil.example', 'http://127.0.0.1:%d' % (e.port + 1),
                   'https://127.0.0.1:%d' % e.port, 'null']:
        ws = WebSocket(e.port, '/ws?token=' + T, origin=origin)
        check('WebSocket from Origin %s: 403' % origin, ws.status == 403, ws.status)
    ws = WebSocket(e.port, '/ws', origin='http://127.0.0.1:%d' % e.port,
                   extra=['Cookie: brickray_token=' + T])
    check('WebSocket with the cookie and its own Origin: 101', ws.status == 101, ws.status)
    ws.close()
    ws = WebSocket(e.port, '/other?token=' + T)
    check('WebSocket on another path: 404', ws.status == 404, ws.status)
    serves('after refused upgrades')

    # --- messages: malformed and unknown ones get an error and the connection lives
    ws = open_ws(e)
    hello = ws.recv_json('hello')
    before = hello['state']
    bad = ['not json', '[1,2]', '{"no":"type"}', '{"type":"nonsense"}', '{"type":"state"}',
           '{"type":"state","state":5}', '{"type":"state","state":{"bogus":1}}',
           '{"type":"state","state":{"view":{"imageZoom":"x"}}}',
           '{"type":"state","state":{"view":{"viewNormal":[0,0,0]}}}',
           '{"type":"state","state":{"size":[9000,10]}}',
           '{"type":"state","state":{"size":[0,10]}}',
           '{"type":"state","state":{"transfer":{"opacity":"wiggle:1"}}}',
           '{"type":"state","state":{"transfer":{"colormap":"/etc/passwd.json"}}}',
           '{"type":"state","state":{"transfer":{"colormap":{"RGBPoints":[0,2,0,0]}}}}',
           '{"type":"state","state":{"options":{"compositor":"nope"}}}',
           '{"type":"state","state":{"options":{"samplingRate":-1}}}',
           '{"type":"state","state":{"timeStep":3}}',
           '{"type":"state","state":{"variable":"nope"}}',
           '{"type":"state","state":{"view":{"axis3DScales":[1,1,2]}}}',
           '{"type":"state","state":{},"seq":"x"}',
           '{"type":"histogram","bins":0}', '{"type":"histogram","bins":100000}']
    for text in bad:
        ws.send(text)
        try:
            m = ws.recv_json('error', timeout=10)
            ok = isinstance(m.get('message'), str) and len(m['message']) > 5
        except Exception as ex:  # noqa: BLE001
            ok, m = False, ex
        check('message %s: an error reply' % text[:50], ok, m)
    ws.send(b'\x00\x01binary', opcode=2)
    check('a binary message: an error reply', 'message' in ws.recv_json('error', timeout=10))
    ws.send('x' * 60000)
    check('a 60 KB malformed message: an error reply', 'message' in ws.recv_json('error', timeout=10))
    ws.send_json({'type': 'histogram', 'bins': 16})
    h = ws.recv_json('histogram')
    check('the connection lives after every refusal', h['bins'] == 16 and sum(h['counts']) == 32 ** 3,
          h)
    st, _, body = e.get(e.url('/state.json'))
    import json
    check('refused states left the shared state as it was', json.loads(body) == before)
    big = WebSocket(e.port, '/ws?token=' + T)
    big.recv_json('hello')
    big.send('{"type":"state","state":{"x":"' + 'y' * 70000 + '"}}')
    code = None
    try:
        while True:
            op, p = big.recv()
            if op == 8:
                code = int.from_bytes(p[:2], 'big') if len(p) >= 2 else 0
                break
    except ConnectionError:
        pass
    check('a message over 64 KiB: closed with 1009', code == 1009, code)
    ws.send_json({'type': 'histogram', 'bins': 8})
    check('the other client lives on', ws.recv_json('histogram')['bins'] == 8)
    ws.close()
    serves('after malformed messages')

    # --- connections: at most 64; the 65th is refused, and the engine serves once they go
    socks = [socket.create_connection(('127.0.0.1', e.port)) for _ in range(64)]
    time.sleep(0.5)
    extra = socket.create_connection(('127.0.0.1', e.port))
    extra.settimeout(5)
    try:
        refused = extra.recv(10) == b''
    except ConnectionResetError:
        refused = True
    except socket.timeout:
        refused = False
    check('the 65th connection is refused', refused)
    for s in socks + [extra]:
        s.close()
    time.sleep(0.5)
    serves('after the connection limit')
finally:
    rc, took = e.stop()
    check('SIGTERM: exit 0 within 5 s', rc == 0 and took < 5, (rc, took))
    e.kill()
finish()
