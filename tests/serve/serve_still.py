"""GET /still.png equals `brickray render` with the state's view, transfer function and options
(<= 1 level of 255 in every channel: the same lattice, PNG lossless), for the start's state and
after clients change view, transfer function (a ParaView colour-map object too), options and size.
Usage: serve_still.py BRICKRAY DATA_DIR [RANKS]   (RANKS > 1: both under mpirun -np RANKS)"""
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from serve_lib import MPIRUN, Engine, check, finish, open_ws  # noqa: E402

exe = sys.argv[1]
ranks = int(sys.argv[3]) if len(sys.argv) > 3 else 1
tmp = tempfile.mkdtemp(prefix='brickray-still-')
INPUT = 'builtin:marschner-lobb:48'
start = ['--size', '160x120', '--colormap', 'viridis', '--opacity', 'ramp:0.1,0.9,0.3',
         '--azimuth', '30', '--elevation', '20', '--threads', '1' if ranks > 1 else '2']


FIXED = []  # the engine's info.fixedArgs: start options the state does not carry


def render(args, out):
    cmd = [exe, 'render', INPUT] + args + FIXED + ['-o', out, '-q', '-f']
    if ranks > 1:
        cmd = MPIRUN + [str(ranks)] + cmd
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    return r.returncode == 0, r.stderr


def same(a, b):
    r = subprocess.run([exe, 'compare', a, b, '--tolerance', '1'], capture_output=True, text=True)
    return r.returncode == 0, r.stdout.strip()


def args_of(state):
    """The `render` options that reproduce a state (what the viewer's Save writes)."""
    view = os.path.join(tmp, 'view.json')
    json.dump(state['view'], open(view, 'w'))
    t, o = state['transfer'], state['options']
    a = ['--view', view, '--size', '%dx%d' % tuple(state['size'])]
    if isinstance(t['colormap'], str):
        a += ['--colormap', t['colormap']]
    else:
        cm = os.path.join(tmp, 'colormap.json')
        json.dump([t['colormap']], open(cm, 'w'))
        a += ['--colormap', cm]
    if t['opacity']:
        a += ['--opacity', t['opacity']]
    if t['range'] is not None:
        a += ['--range', '%r:%r' % tuple(t['range'])]
    a += ['--sampling-rate', repr(o['samplingRate']), '--ert', repr(o['ert']),
          '--empty-skip', '1' if o['skipEmpty'] else '0',
          '--background', ','.join(repr(c) for c in o['background']),
          '--compositor', o['compositor']]
    if o['shade']:
        a.append('--shade')
    return a


def still_of(e, name):
    st, _, png = e.get(e.url('/still.png'))
    path = os.path.join(tmp, name)
    open(path, 'wb').write(png)
    return st == 200 and png[:4] == b'\x89PNG', path


label = 'P=%d' % ranks
e = Engine(exe, [INPUT] + start, ranks=ranks)
try:
    FIXED += json.loads(e.get(e.url('/info.json'))[2])['fixedArgs']
    # The engine loads ghost 2 (for shading); the still must equal a ghost-1 render all the same.
    check(label + ': info.fixedArgs needs no --ghost (the picture does not depend on it)',
          '--ghost' not in FIXED, FIXED)
    ok, served = still_of(e, 'served0.png')
    check(label + ': /still.png is a PNG', ok)
    done, err = render(start, os.path.join(tmp, 'cli0.png'))
    check(label + ': render with the same options runs', done, err)
    ok, why = same(served, os.path.join(tmp, 'cli0.png'))
    check(label + ': the start\'s still equals render with the same options', ok, why)
    st, _, body = e.get(e.url('/state.json'))
    state = json.loads(body)
    done, err = render(args_of(state), os.path.join(tmp, 'cli1.png'))
    ok, why = same(served, os.path.join(tmp, 'cli1.png'))
    check(label + ': ... and render with the state saved as view file and options', done and ok,
          (why, err))

    ws = open_ws(e)
    ws.recv_json('hello')
    changes = [
        ('a view', {'view': {'viewNormal': [0.3, 0.5, 0.81], 'viewUp': [0, 1, 0], 'imageZoom': 1.3,
                             'imagePan': [0.05, -0.02]}}),
        ('orthographic', {'view': {'perspective': False}}),
        ('a transfer function with a range', {'transfer': {'colormap': 'inferno',
                                                           'opacity': 'points:0,0;0.5,0.2;1,0.6',
                                                           'range': [0.1, 0.9]}}),
        ('a ParaView colour-map object', {'transfer': {'colormap': {
            'RGBPoints': [0, 0, 0, 1, 0.5, 1, 1, 1, 1, 1, 0, 0], 'ColorSpace': 'Lab',
            'Points': [0, 0, 0.5, 0, 1, 0.4, 0.5, 0]}, 'opacity': '', 'range': None}}),
        ('options and size', {'options': {'samplingRate': 2.5, 'shade': True, 'ert': 0.95,
                                          'background': [0.2, 0.1, 0.3]}, 'size': [131, 97]}),
    ]
    previous = open(served, 'rb').read()
    for i, (name, partial) in enumerate(changes):
        ws.send_json({'type': 'state', 'state': partial, 'interactive': False, 'seq': i + 1})
        got = ws.recv_json('state')
        ok, served = still_of(e, 'served%d.png' % (i + 2))
        st, _, body = e.get(e.url('/state.json'))
        state = json.loads(body)
        done, err = render(args_of(state), os.path.join(tmp, 'cli%d.png' % (i + 2)))
        same_ok, why = same(served, os.path.join(tmp, 'cli%d.png' % (i + 2)))
        check('%s: after %s the still equals render of the saved state' % (label, name),
              ok and done and same_ok and got['state'] == state, (why, err))
        # ... and is another picture than before the change (so the comparison could fail).
        now = open(served, 'rb').read()
        differ, _ = same(served, os.path.join(tmp, 'served%d.png' % (i + 1)))
        check('%s: %s changed the picture' % (label, name), now != previous and not differ)
        previous = now
    ws.close()
finally:
    rc, took = e.stop()
    check(label + ': SIGTERM: exit 0 within 5 s', rc == 0 and took < 5, (rc, took))
    e.kill()
finish()
