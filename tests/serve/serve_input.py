"""Time steps and variables: a state's timeStep or variable makes every rank read that step of that
variable (collectively), the info and histogram follow, the still equals `render --time --var`,
and a step that does not exist is refused with the state kept. Alone and under mpirun -np 2.
Usage: serve_input.py BRICKRAY DATA_DIR"""
import json
import os
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from serve_lib import MPIRUN, Engine, check, finish, open_ws  # noqa: E402

exe = sys.argv[1]
tmp = tempfile.mkdtemp(prefix='brickray-input-')
nc = os.path.join(tmp, 'tv.nc')
n = 12
# a(time, z, y, x) and b: step t of a is x + 10 t, b is 100 - y (so ranges and histograms differ).
vals_a = ','.join(str(x + 10 * t) for t in range(2) for z in range(n) for y in range(n)
                  for x in range(n))
vals_b = ','.join(str(100 - y) for t in range(2) for z in range(n) for y in range(n)
                  for x in range(n))
cdl = ('netcdf tv {\ndimensions:\n time = UNLIMITED ;\n z = %d ;\n y = %d ;\n x = %d ;\n'
       'variables:\n float a(time, z, y, x) ;\n float b(time, z, y, x) ;\ndata:\n a = %s ;\n'
       ' b = %s ;\n}\n' % (n, n, n, vals_a, vals_b))
open(os.path.join(tmp, 'tv.cdl'), 'w').write(cdl)
subprocess.run(['ncgen', '-o', nc, os.path.join(tmp, 'tv.cdl')], check=True)
SIZE = ['--size', '96x80']


def compare(png, args, ranks):
    out = os.path.join(tmp, 'cli.png')
    cmd = [exe, 'render', nc] + SIZE + args + ['-o', out, '-q', '-f']
    if ranks > 1:
        cmd = MPIRUN + [str(ranks)] + cmd
    r = subprocess.run(cmd, capture_output=True, text=True)
    c = subprocess.run([exe, 'compare', png, out, '--tolerance', '1'], capture_output=True,
                       text=True)
    return r.returncode == 0 and c.returncode == 0, (r.stderr, c.stdout)


for ranks in ([1, 2] if shutil.which('mpirun') else [1]):
    L = 'P=%d' % ranks
    e = Engine(exe, [nc] + SIZE + ['--threads', '1'], ranks=ranks)
    try:
        ws = open_ws(e)
        hello = ws.recv_json('hello')
        info = hello['info']
        check(L + ': info names 2 time steps and the variables a, b',
              info['timeSteps'] == 2 and info['variables'] == ['a', 'b'] and
              info['variable'] == 'a' and info['range'] == [0, 11], info)
        ws.send_json({'type': 'histogram', 'bins': 12})
        h0 = ws.recv_json('histogram')
        check(L + ': step 0 of a: 12 equal bins', h0['counts'] == [n * n] * 12, h0)
        ws.send_json({'type': 'state', 'state': {'timeStep': 1}, 'seq': 1})
        i1 = ws.recv_json('info')['info']
        check(L + ': timeStep 1: every rank reads it, the info follows',
              i1['range'] == [10, 21], i1['range'])
        f, _ = ws.recv_frame(still=True)
        check(L + ': the frame reports the read time', f['stats']['read_s'] > 0, f['stats'])
        st, _, png = e.get(e.url('/still.png'))
        open(os.path.join(tmp, 's1.png'), 'wb').write(png)
        ok, why = compare(os.path.join(tmp, 's1.png'), ['--time', '1'], ranks)
        check(L + ': its still equals render --time 1', ok, why)
        ws.send_json({'type': 'state', 'state': {'variable': 'b'}, 'seq': 2})
        i2 = ws.recv_json('info')['info']
        check(L + ': variable b: read, the info follows', i2['variable'] == 'b' and
              i2['range'] == [89, 100], i2['range'])
        ws.send_json({'type': 'histogram', 'bins': 12})
        h2 = ws.recv_json('histogram')
        check(L + ': the histogram is b\'s', h2['lo'] == 89 and sum(h2['counts']) == n ** 3, h2)
        st, _, png = e.get(e.url('/still.png'))
        open(os.path.join(tmp, 's2.png'), 'wb').write(png)
        ok, why = compare(os.path.join(tmp, 's2.png'), ['--time', '1', '--var', 'b'], ranks)
        check(L + ': its still equals render --time 1 --var b', ok, why)
        before = json.loads(e.get(e.url('/state.json'))[2])
        ws.send_json({'type': 'state', 'state': {'timeStep': 2}, 'seq': 3})
        m = ws.recv_json('error')
        after = json.loads(e.get(e.url('/state.json'))[2])
        check(L + ': a step that does not exist is refused; the state is kept',
              'timeStep' in m['message'] and before == after, m)
        # An error during a frame (here: the file is gone when step 0 is read again) reaches the
        # clients as a message; the state goes back to what the bricks hold; the engine goes on.
        os.rename(nc, nc + '.away')
        ws.send_json({'type': 'state', 'state': {'timeStep': 0}, 'seq': 4})
        m, back = None, None
        while m is None or back is None:  # the revert's state, then the error (any order)
            got = ws.recv_json()
            if got['type'] == 'error':
                m = got
            elif got['type'] == 'state' and got['by'] == 0:
                back = got
        os.rename(nc + '.away', nc)
        st, _, png = e.get(e.url('/still.png'))
        check(L + ': a read that fails mid-session: an error message, the state reverted, the '
              'engine goes on', 'tv.nc' in m['message'] and back['state']['timeStep'] == 1 and
              st == 200 and
              png[:4] == b'\x89PNG', (m, back['state']['timeStep'], st))
        ws.close()
    finally:
        rc, took = e.stop()
        check(L + ': SIGTERM: exit 0 within 5 s', rc == 0 and took < 5, (rc, took))
        e.kill()
finish()
