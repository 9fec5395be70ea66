"""Writes the binary STL meshes of this folder (python3 make_meshes.py; only the standard library).

Each is a closed hexahedron of 8 vertices and 12 outward triangles whose float32 coordinates are exact, so that its
unit-density inertia is known in closed form: the box [-a, a] x [-b, b] x [-c, c] (a = 1, b = 0.75, c = 0.5)
sheared along x by +-d on its y = +-b faces (x' = x + (d / b) y) has volume V = 8abc = 3 and, about its centre,
  Ixx = V (b^2 + c^2) / 3 = 0.8125,  Iyy = 1.25 + d^2,  Izz = 1.5625 + d^2,  Ixy = -V d b / 3 = -0.75 d,
  Ixz = Iyz = 0.
- sheared_box_2e-23.stl: d = 2^-23, |Ixy| / Izz = 5.7e-8, below MuJoCo 4.0.1's mesh eig3 tolerance (1e-7
  relative): MuJoCo keeps the file's axes and drops Ixy.
- sheared_box_2e-10.stl: d = 2^-10, |Ixy| / Izz = 4.7e-4: MuJoCo diagonalises it (also when scaled to 4 mm,
  where Ixy at density 1000 is 6.7e-13 kg m^2, below an absolute 2e-15-per-unit-density threshold).
- near_square_sheared_box.stl: a = 1 - 2^-23, b = 1, c = 0.5, d = 2^-22: Ixx - Iyy and |Ixy| are 1.2e-7 of Izz
  (just above the tolerance: MuJoCo turns the axes by about 45 degrees about z).
- jittered_box.stl: the sheared box (d = 0.1) with every triangle's vertices moved independently by up to 0.01
  (seeded): an irregular triangle soup (36 distinct vertices) as meshes from CAD exports are.
"""
import random
import struct


def f32(x):
    return struct.unpack('<f', struct.pack('<f', x))[0]


def write_stl(path, tris):
    with open(path, 'wb') as f:
        f.write(b'impedance-lab mesh inertia test'.ljust(80, b' '))
        f.write(struct.pack('<I', len(tris)))
        for t in tris:
            f.write(struct.pack('<3f', 0, 0, 0))
            for v in t:
                f.write(struct.pack('<3f', *v))
            f.write(b'\0\0')


def hexahedron(p):
    """12 outward triangles of the corners p[4 ix + 2 iy + iz] (0: the minus side)."""
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    tris = []
    for a, b, c, d in quads:
        tris += [(p[a], p[b], p[c]), (p[a], p[c], p[d])]
    return tris


def sheared(a, b, c, d, exact=True):
    p = [((a if ix else -a) + (d if iy else -d), b if iy else -b, c if iz else -c)
         for ix in (0, 1) for iy in (0, 1) for iz in (0, 1)]
    assert not exact or all(f32(x) == x for v in p for x in v), 'a vertex is not a float32'
    return [tuple(f32(x) for x in v) for v in p]


def main():
    write_stl('sheared_box_2e-23.stl', hexahedron(sheared(1.0, 0.75, 0.5, 2.0 ** -23)))
    write_stl('sheared_box_2e-10.stl', hexahedron(sheared(1.0, 0.75, 0.5, 2.0 ** -10)))
    write_stl('near_square_sheared_box.stl', hexahedron(sheared(1.0 - 2.0 ** -23, 1.0, 0.5, 2.0 ** -22)))
    rng = random.Random(3)
    jitter = [tuple(tuple(f32(x + f32(rng.uniform(-1, 1) * 0.01)) for x in v) for v in t)
              for t in hexahedron(sheared(1.0, 0.75, 0.5, 0.1, exact=False))]
    write_stl('jittered_box.stl', jitter)


main()
