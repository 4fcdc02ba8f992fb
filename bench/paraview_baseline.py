#!/usr/bin/env python3
"""ParaView/VTK ray-cast baselines for brickray's bench protocol (docs/design.md §7).

Renders the Marschner-Lobb signal (256^3 float32 on [-1,1]^3, f_M = 6, alpha = 0.25, the same
function as brickray's builtin:marschner-lobb) with one of VTK's volume mappers:

  * `--mapper fixed` (default): vtkFixedPointVolumeRayCastMapper, the CPU mapper behind
    ParaView's "Ray Cast Only" volume rendering mode;
  * `--mapper gpu`: vtkGPUVolumeRayCastMapper (vtkOpenGLGPUVolumeRayCastMapper), ParaView's
    default "GPU Based" mode; without a GPU it runs on Mesa's llvmpipe, whose threads the
    script sets to --threads (LP_NUM_THREADS, unless already set);

using brickray's defaults:

  * transfer function over the data range: ParaView's "Cool to Warm" (diverging) colours,
    opacity 0 up to u = 0.1 then linear to 0.5 at u = 1 (brickray's default `ramp:0.1,1,0.5`),
    scalar opacity unit distance = the grid spacing, linear interpolation, no shading;
  * sample distance = the grid spacing (2/255), automatic sample-distance adjustment off,
    image sample distance 1 (every pixel);
  * VisIt's default View3D: focus at the centre, view normal +z (looking down -z), up +y,
    30 degree view angle, parallel scale = half the bounding-box diagonal, eye at
    parallelScale / tan(15 deg), perspective, near/far = d -/+ 2 * parallelScale;
  * the bench protocol: one first frame (timed on its own), then N frames (default 36), the
    first half rotating view normal and up about the world X axis, the rest about Y, in equal
    steps of a full turn (20 degrees for 36 frames), exactly as brickray's runBench.

It runs under pvpython or any Python whose `vtkmodules` has the OpenGL2 rendering modules
(Debian's python3-vtk9). It needs an X display (Debian's VTK and ParaView are built for GLX
only, no EGL/OSMesa), so run it as

    xvfb-run -a -s "-screen 0 1280x1024x24" python3 bench/paraview_baseline.py --threads 2 [--mapper gpu]

Every Render() is followed by the window's WaitForCompletion() (glFinish), so that a frame's
time includes llvmpipe finishing its drawing.

Prints a summary and optionally writes a JSON file with the same key names as brickray's
stats file (first_frame_s, mean_frame_s, median_frame_s, fps, frame_seconds, ...).
"""

import argparse
import json
import math
import statistics
import sys
import time

import os

try:
    import numpy as np
except ImportError:
    sys.exit("paraview_baseline: numpy is missing for %s (Debian: apt-get install python3-numpy)"
             % sys.executable)


def system_busy_s():
    """CPU seconds all processes have spent busy so far (from /proc/stat), or None."""
    try:
        with open("/proc/stat") as f:
            v = [int(x) for x in f.readline().split()[1:]]
        idle = v[3] + (v[4] if len(v) > 4 else 0)  # idle + iowait
        return (sum(v[:8]) - idle) / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError):
        return None


def own_cpu_s():
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


def marschner_lobb(n, fm=6.0, alpha=0.25):
    """The signal sampled at nodes -1 + 2 i / (n - 1), as a (z, y, x) float32 array."""
    t = np.linspace(-1.0, 1.0, n, dtype=np.float64)  # -1 + 2 i/(n-1), exact end points
    x = t[np.newaxis, :]
    y = t[:, np.newaxis]
    r = np.sqrt(x * x + y * y)  # (y, x)
    rho = np.cos(2.0 * math.pi * fm * np.cos(math.pi * r / 2.0))
    ring = alpha * (1.0 + rho)  # (y, x)
    ramp = 1.0 - np.sin(math.pi * t / 2.0)  # (z,)
    v = (ramp[:, np.newaxis, np.newaxis] + ring[np.newaxis, :, :]) / (2.0 * (1.0 + alpha))
    return v.astype(np.float32)


def rotate(v, k, deg):
    """Rodrigues rotation of vector v about unit axis k (as brickray's Camera.cpp)."""
    a = math.radians(deg)
    v = np.asarray(v, dtype=np.float64)
    k = np.asarray(k, dtype=np.float64)
    c, s = math.cos(a), math.sin(a)
    return v * c + np.cross(k, v) * s + k * (np.dot(k, v) * (1.0 - c))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=256, help="grid points per axis (default 256)")
    ap.add_argument("--size", default="1024x933", help="image WxH (default 1024x933)")
    ap.add_argument("--frames", type=int, default=36, help="rotating frames after the first (default 36)")
    ap.add_argument("--threads", type=int, default=2, help="ray-casting threads (default 2)")
    ap.add_argument("--mapper", choices=("fixed", "gpu"), default="fixed",
                    help="fixed: vtkFixedPointVolumeRayCastMapper (CPU); gpu: vtkGPUVolumeRayCastMapper")
    ap.add_argument("--out", default="", help="PNG of the first frame (optional)")
    ap.add_argument("--json", default="", help="write timings as JSON (optional)")
    args = ap.parse_args()
    W, H = (int(s) for s in args.size.lower().split("x"))
    n = args.n
    # llvmpipe reads this when the GL context is made (the first Render), after this point.
    os.environ.setdefault("LP_NUM_THREADS", str(args.threads))

    if not os.environ.get("DISPLAY"):  # else VTK's GLX window aborts the process
        sys.exit('paraview_baseline: no X display: run it under xvfb-run -a -s "-screen 0 1280x1024x24"')
    try:
        from vtkmodules.vtkCommonCore import vtkMultiThreader, vtkVersion
        from vtkmodules.vtkCommonCore import vtkSMPTools
        from vtkmodules.vtkCommonDataModel import vtkImageData, vtkPiecewiseFunction
        from vtkmodules.vtkRenderingCore import (vtkColorTransferFunction, vtkRenderer, vtkRenderWindow,
                                                 vtkVolume, vtkVolumeProperty, vtkWindowToImageFilter)
        from vtkmodules.vtkRenderingVolume import vtkFixedPointVolumeRayCastMapper, vtkGPUVolumeRayCastMapper
        from vtkmodules.util import numpy_support
        import vtkmodules.vtkRenderingOpenGL2  # noqa: F401  (registers the OpenGL render window)
        import vtkmodules.vtkRenderingVolumeOpenGL2  # noqa: F401
        from vtkmodules.vtkIOImage import vtkPNGWriter
    except ImportError as e:
        sys.exit("paraview_baseline: VTK's Python modules are missing for %s (%s; Debian: apt-get "
                 "install python3-vtk9, or run pvpython)" % (sys.executable, e))

    # Threads: the fixed-point mapper uses its own vtkMultiThreader; cap the global maximum
    # and the SMP backend too so that no part of the pipeline uses more than asked.
    vtkMultiThreader.SetGlobalMaximumNumberOfThreads(args.threads)
    vtkMultiThreader.SetGlobalDefaultNumberOfThreads(args.threads)
    vtkSMPTools.Initialize(args.threads)

    # ---- data (timed as "read", like brickray's generation of builtin volumes) ----
    t0 = time.perf_counter()
    vol = marschner_lobb(n)
    img = vtkImageData()
    img.SetDimensions(n, n, n)
    h = 2.0 / (n - 1)
    img.SetOrigin(-1.0, -1.0, -1.0)
    img.SetSpacing(h, h, h)
    arr = numpy_support.numpy_to_vtk(vol.ravel(order="C"), deep=1, array_type=None)
    arr.SetName("ml")
    img.GetPointData().SetScalars(arr)
    read_s = time.perf_counter() - t0
    lo, hi = float(vol.min()), float(vol.max())
    del vol

    # ---- transfer function over the data range ----
    def at(u):
        return lo + u * (hi - lo)

    ctf = vtkColorTransferFunction()
    ctf.SetColorSpaceToDiverging()  # ParaView's "Cool to Warm" preset
    ctf.AddRGBPoint(at(0.0), 0.231373, 0.298039, 0.752941)
    ctf.AddRGBPoint(at(0.5), 0.865003, 0.865003, 0.865003)
    ctf.AddRGBPoint(at(1.0), 0.705882, 0.0156863, 0.14902)
    otf = vtkPiecewiseFunction()
    otf.AddPoint(at(0.0), 0.0)
    otf.AddPoint(at(0.1), 0.0)
    otf.AddPoint(at(1.0), 0.5)

    prop = vtkVolumeProperty()
    prop.SetColor(ctf)
    prop.SetScalarOpacity(otf)
    prop.SetScalarOpacityUnitDistance(h)
    prop.SetInterpolationTypeToLinear()
    prop.ShadeOff()

    if args.mapper == "fixed":
        mapper = vtkFixedPointVolumeRayCastMapper()
        mapper.SetNumberOfThreads(args.threads)
        mapper.SetInteractiveSampleDistance(h)
        mapper.IntermixIntersectingGeometryOff()
    else:
        mapper = vtkGPUVolumeRayCastMapper()  # the factory gives vtkOpenGLGPUVolumeRayCastMapper
        mapper.UseJitteringOff()
    mapper.SetInputData(img)
    mapper.SetBlendModeToComposite()
    mapper.AutoAdjustSampleDistancesOff()
    mapper.LockSampleDistanceToInputSpacingOff()
    mapper.SetSampleDistance(h)
    mapper.SetImageSampleDistance(1.0)
    mapper.SetMinimumImageSampleDistance(1.0)
    mapper.SetMaximumImageSampleDistance(1.0)

    volume = vtkVolume()
    volume.SetMapper(mapper)
    volume.SetProperty(prop)

    ren = vtkRenderer()
    ren.SetBackground(0.0, 0.0, 0.0)
    ren.AddVolume(volume)
    win = vtkRenderWindow()
    win.SetOffScreenRendering(1)
    win.SetSize(W, H)
    win.AddRenderer(ren)
    win.SetMultiSamples(0)

    # ---- VisIt default View3D ----
    focus = np.zeros(3)
    parallel_scale = 0.5 * math.sqrt(3.0 * 2.0 ** 2)  # half the bounding-box diagonal
    view_angle = 30.0
    dist = parallel_scale / math.tan(math.radians(view_angle / 2.0))
    n0, up0 = np.array([0.0, 0.0, 1.0]), np.array([0.0, 1.0, 0.0])
    cam = ren.GetActiveCamera()
    cam.SetViewAngle(view_angle)
    cam.ParallelProjectionOff()

    def set_view(nrm, up):
        cam.SetFocalPoint(*focus)
        cam.SetPosition(*(focus + nrm * dist))
        cam.SetViewUp(*up)
        cam.SetClippingRange(dist - 2.0 * parallel_scale, dist + 2.0 * parallel_scale)

    # ---- first frame: mapper set-up (scalar conversion, min-max volume, tables) + frame ----
    set_view(n0, up0)
    t0 = time.perf_counter()
    win.Render()
    win.WaitForCompletion()
    first_render_s = time.perf_counter() - t0
    gl_renderer = ""
    for line in win.ReportCapabilities().splitlines():
        if line.startswith("OpenGL renderer string:"):
            gl_renderer = line.split(":", 1)[1].strip()

    if args.out:
        w2i = vtkWindowToImageFilter()
        w2i.SetInput(win)
        w2i.ReadFrontBufferOff()
        w2i.Update()
        pw = vtkPNGWriter()
        pw.SetFileName(args.out)
        pw.SetInputConnection(w2i.GetOutputPort())
        pw.Write()

    # ---- rotating frames ----
    nx = args.frames // 2
    ny = args.frames - nx
    frame_s = []
    cpu_s = []
    draw_s = []  # the mapper's own TimeToDraw: ray casting + drawing its image, no window clear/swap
    busy0, own0 = system_busy_s(), own_cpu_s()
    for i in range(args.frames):
        if i < nx:
            k, deg = (1.0, 0.0, 0.0), 360.0 * (i + 1) / nx
        else:
            k, deg = (0.0, 1.0, 0.0), 360.0 * (i - nx + 1) / ny
        set_view(rotate(n0, k, deg), rotate(up0, k, deg))
        t0, c0 = time.perf_counter(), time.process_time()
        win.Render()
        win.WaitForCompletion()
        frame_s.append(time.perf_counter() - t0)
        cpu_s.append(time.process_time() - c0)
        draw_s.append(mapper.GetTimeToDraw())
    busy1, own1 = system_busy_s(), own_cpu_s()
    # CPU time that *other* processes (and Xvfb) used while the frames ran: a contamination check.
    other_cpu = (busy1 - busy0) - (own1 - own0) if busy0 is not None else float("nan")

    mean = sum(frame_s) / len(frame_s) if frame_s else 0.0
    med = statistics.median(frame_s) if frame_s else 0.0
    res = {
        "tool": "VTK " + mapper.GetClassName(),
        "mapper": mapper.GetClassName(),
        "vtk_version": vtkVersion.GetVTKVersion(),
        "gl_renderer": gl_renderer,
        "lp_num_threads": os.environ.get("LP_NUM_THREADS", ""),
        "input": "marschner-lobb numpy %d^3 float32" % n,
        "dims": [n, n, n],
        "image": [W, H],
        "threads_requested": args.threads,
        "threads_mapper": mapper.GetNumberOfThreads() if args.mapper == "fixed" else 0,
        "data_range": [lo, hi],
        "sample_distance": mapper.GetSampleDistance(),
        "frames": args.frames,
        "read_s": read_s,
        "first_render_s": first_render_s,
        "first_frame_s": read_s + first_render_s,
        "mean_frame_s": mean,
        "median_frame_s": med,
        "min_frame_s": min(frame_s) if frame_s else 0.0,
        "max_frame_s": max(frame_s) if frame_s else 0.0,
        "fps": 1.0 / mean if mean > 0 else 0.0,
        "mapper_time_to_draw_mean_s": sum(draw_s) / len(draw_s) if draw_s else 0.0,
        "mapper_time_to_draw_median_s": statistics.median(draw_s) if draw_s else 0.0,
        "mapper_time_to_draw_s": draw_s,
        "frames_wall_s": sum(frame_s),
        "frames_own_cpu_s": sum(cpu_s),
        "frames_other_cpu_s": other_cpu,
        "nproc": os.cpu_count(),
        "frame_seconds": frame_s,
        "frame_cpu_seconds": cpu_s,  # the process's CPU (all its threads, llvmpipe's too) per frame
    }
    print("vtk %s, %s, %d thread(s) (mapper reports %d, LP_NUM_THREADS %s), GL %s, image %dx%d, "
          "data range [%.6g, %.6g]" % (res["vtk_version"], mapper.GetClassName(), args.threads,
                                       res["threads_mapper"], res["lp_num_threads"], gl_renderer, W,
                                       H, lo, hi))
    print("read %.4f s, first render %.4f s, first frame (read + render) %.4f s"
          % (read_s, first_render_s, read_s + first_render_s))
    print("frames %d: mean %.4f s, median %.4f s, min %.4f s, max %.4f s, %.3f fps"
          % (args.frames, mean, med, res["min_frame_s"], res["max_frame_s"], res["fps"]))
    print("mapper TimeToDraw (ray cast + image draw, inside Render): mean %.4f s, median %.4f s"
          % (res["mapper_time_to_draw_mean_s"], res["mapper_time_to_draw_median_s"]))
    print("frames wall %.2f s, own cpu %.2f s (%.2f cores busy), other processes' cpu %.2f s"
          % (sum(frame_s), sum(cpu_s), sum(cpu_s) / max(sum(frame_s), 1e-9), other_cpu))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(res, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
