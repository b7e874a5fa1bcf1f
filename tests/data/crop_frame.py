"""Crops a swarf frame to the chip and what lies within 10 dx of it: workpiece particles
(body 0), written with their positions and body id only."""
import re, base64, struct, sys
src, dst, H, dx = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4])
t = open(src).read()
def arrays(t):
    for m in re.finditer(r'<DataArray ([^>]*)>([^<]*)</DataArray>', t):
        tag, body = m.group(1), m.group(2)
        name = re.search(r'Name="([^"]*)"', tag)
        b = base64.b64decode(body.strip()); n = struct.unpack('<I', b[:4])[0]
        yield (name.group(1) if name else None), re.search(r'type="([^"]*)"', tag).group(1), b[4:4+n]
pts = body = None
for name, ty, data in arrays(t):
    if name is None and ty == 'Float64': pts = struct.unpack('<%dd' % (len(data)//8), data)
    if name == 'body': body = struct.unpack('<%di' % (len(data)//4), data)
xy = [(pts[3*i], pts[3*i+1]) for i in range(len(pts)//3)]
wp = [i for i in range(len(xy)) if body[i] == 0]
chip = [i for i in wp if xy[i][1] > H + dx / 2]
r2 = (10 * dx) ** 2
keep = [i for i in wp if any((xy[i][0] - xy[c][0]) ** 2 + (xy[i][1] - xy[c][1]) ** 2 < r2 for c in chip)]
enc = lambda b: base64.b64encode(struct.pack('<I', len(b)) + b).decode()
n = len(keep)
P = enc(struct.pack('<%dd' % (3*n), *[c for i in keep for c in (xy[i][0], xy[i][1], 0.0)]))
B = enc(struct.pack('<%di' % n, *[0]*n))
C = enc(struct.pack('<%dq' % n, *range(n))); O = enc(struct.pack('<%dq' % n, *range(1, n+1))); T = enc(bytes([1]*n))
out = f'''<?xml version="1.0"?>
<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" header_type="UInt32">
<UnstructuredGrid><Piece NumberOfPoints="{n}" NumberOfCells="{n}">
<PointData>
<DataArray type="Int32" Name="body" format="binary">{B}</DataArray>
</PointData>
<Points><DataArray type="Float64" NumberOfComponents="3" format="binary">{P}</DataArray></Points>
<Cells>
<DataArray type="Int64" Name="connectivity" format="binary">{C}</DataArray>
<DataArray type="Int64" Name="offsets" format="binary">{O}</DataArray>
<DataArray type="UInt8" Name="types" format="binary">{T}</DataArray>
</Cells>
</Piece></UnstructuredGrid></VTKFile>
'''
open(dst, 'w').write(out)
print(n, 'points, chip', sum(1 for i in keep if xy[i][1] > H + dx/2))
