"""The particle arrangement of the chip along the rake face, from swarf frames.

For a tool at rake 0° (the rake face vertical, the chip flowing up it in +y), the workpiece
particles whose centres lie 0–1 particle widths beyond the tool's outermost particle
centres on the rake face, 3–25 widths above the tool's lowest particle, are the rake face's
contact layer. For each of them, over the frames given:

- G_t h = h Σ_j V_j ∂W_ij/∂y_i, the tangential part of the kernel-gradient sum (zero for a
  complete, evenly spaced kernel), split into the pairs within the contact layer and those
  with the particles behind it. A pressure p pushes the particle along the face with
  −2 p V_i G_t (the isotropic boundary term of the momentum equation).
- B_tn = Σ_j V_j |W'_ij| r_ij e_x e_y, the shear part of the arrangement's second moment
  (B = I for a complete, evenly spaced kernel). The discrete stress that the pair forces of
  a uniform pressure carry is −p B, so −p B_tn is the shear stress the arrangement makes of
  a pressure.

V_j is taken as Δx² (the densities differ from ρ₀ by a few per cent), W is the cubic
B-spline with h = 1.5 Δx, as in `docs/model.md`. Standard library only.

    python3 examples/diagnostics/contact_layer.py DX FRAME.vtu [FRAME.vtu ...]
"""
import base64, math, re, struct, sys


def arrays(path):
    text = open(path).read()
    out = {}
    for m in re.finditer(r'<DataArray ([^>]*)>([^<]*)</DataArray>', text):
        tag, body = m.group(1), m.group(2)
        name = re.search(r'Name="([^"]*)"', tag)
        ty = re.search(r'type="([^"]*)"', tag).group(1)
        raw = base64.b64decode(body.strip())
        n = struct.unpack('<I', raw[:4])[0]
        code = {'Float64': 'd', 'Int32': 'i', 'Int64': 'q', 'UInt8': 'B'}[ty]
        size = struct.calcsize(code)
        out[name.group(1) if name else 'points'] = struct.unpack('<%d%s' % (n // size, code), raw[4:4 + n])
    return out


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    dx = float(sys.argv[1])
    h, vol = 1.5 * dx, dx * dx
    norm = 10.0 / (7.0 * math.pi * h ** 3)
    samples, second = [], {1: [], 2: []}
    for path in sys.argv[2:]:
        a = arrays(path)
        pts, body, vel = a['points'], a['body'], a['velocity']
        xy = [(pts[3 * i], pts[3 * i + 1]) for i in range(len(body))]
        tool = [xy[i] for i in range(len(body)) if body[i] == 1]
        work = [i for i in range(len(body)) if body[i] == 0]
        tip = min(p[1] for p in tool)
        face = max(p[0] for p in tool if p[1] > tip + 3 * dx)
        cell = 2 * h
        grid = {}
        for i in work:
            grid.setdefault((int(xy[i][0] // cell), int(xy[i][1] // cell)), []).append(i)
        depth = {i: (xy[i][0] - face) / dx for i in work}
        for i in work:
            d, up = depth[i], (xy[i][1] - tip) / dx
            if not (0 <= d < 3 and 3 < up < 25):
                continue
            cx, cy = int(xy[i][0] // cell), int(xy[i][1] // cell)
            own = behind = b_tn = 0.0
            for gx in (cx - 1, cx, cx + 1):
                for gy in (cy - 1, cy, cy + 1):
                    for j in grid.get((gx, gy), ()):
                        rx, ry = xy[i][0] - xy[j][0], xy[i][1] - xy[j][1]
                        r = math.hypot(rx, ry)
                        q = r / h
                        if j == i or q >= 2:
                            continue
                        dw = norm * ((-3 * q + 2.25 * q * q) if q < 1 else -0.75 * (2 - q) ** 2)
                        g = vol * dw * ry / r * h
                        if depth[j] < 1:
                            own += g
                        else:
                            behind += g
                        b_tn += vol * -dw * rx * ry / r
            if d < 1:
                samples.append((up, own, behind, b_tn, vel[3 * i + 1]))
            else:
                second[int(d)].append(b_tn)
    if not samples:
        sys.exit('no contact layer on the rake face in these frames')
    mean = lambda xs: sum(xs) / len(xs) if xs else float('nan')
    print('contact layer: %d samples; G_t h %.4f (within the layer %.4f, with the particles behind %.4f); B_tn %.4f'
          % (len(samples), mean([s[1] + s[2] for s in samples]), mean([s[1] for s in samples]),
             mean([s[2] for s in samples]), mean([s[3] for s in samples])))
    for k in (1, 2):
        print('layer %d-%d widths behind: B_tn %.4f (%d samples)' % (k, k + 1, mean(second[k]), len(second[k])))
    print('widths up the face | samples | G_t h within | G_t h behind | v_y [m/s]')
    for lo in range(3, 25, 4):
        s = [x for x in samples if lo <= x[0] < lo + 4]
        if s:
            print('%2d-%2d | %3d | %.4f | %.4f | %.2f'
                  % (lo, lo + 4, len(s), mean([x[1] for x in s]), mean([x[2] for x in s]), mean([x[4] for x in s])))


if __name__ == '__main__':
    main()
