"""Floor plans of tools/gen-worlds.py's suite: rooms and doors, an apartment, a large corridor loop,
narrow passages and a long lab. Axis-aligned walls, 8 cm thick, 2 cm raster.

Coordinates inside each function are metres from the inner corner of the outer wall (o = 8 cm
from the map origin); interior walls are centred on the coordinates given, doors are clear widths.
"""
from .raster import FREE, WALL_M, Raster

T = WALL_M


def _floor(width_m, height_m, res_m=0.02):
    """A raster holding a width_m x height_m interior inside 8 cm outer walls."""
    r = Raster(width_m + 2 * T, height_m + 2 * T, res_m)
    r.frame(0, 0, r.width_m, r.height_m)
    return r


def rooms_doors():
    """8 x 6 m: a 1.2 m hallway across the middle, three rooms south and two north, 0.6 m doors."""
    r = _floor(8.0, 6.0)
    o = T
    r.wall_x(o, o + 8.0, o + 2.4, [(o + 1.25, 0.6), (o + 4.0, 0.6), (o + 6.75, 0.6)])
    r.wall_x(o, o + 8.0, o + 3.6, [(o + 2.0, 0.6), (o + 6.0, 0.6)])
    r.wall_y(o, o + 2.4, o + 2.5, [(o + 1.0, 0.6)])          # south rooms 1-2 joined by a door
    r.wall_y(o, o + 2.4, o + 5.5)
    r.wall_y(o + 3.6, o + 6.0, o + 4.0, [(o + 5.0, 0.6)])    # north rooms joined by a door
    r.box(o + 6.2, o, o + 8.0, o + 0.5)                       # a cabinet in the south-east room
    r.box(o + 0.0, o + 5.2, o + 1.2, o + 6.0)                 # a desk in the north-west room
    start = (o + 1.0, o + 3.0, 0.0)
    return (r, start, "HandyMap rooms_doors: 8 x 6 m, five rooms off a hallway, 0.6 m doors (2 cm)",
            (), ())


def door_rooms():
    """5 x 2.4 m: two rooms joined by one 0.6 m door off the start's line of sight (the test world
    of exploration through doors)."""
    r = _floor(5.0, 2.4)
    o = T
    r.wall_y(o, o + 2.4, o + 2.5, [(o + 0.6, 0.6)])
    start = (o + 1.0, o + 1.6, 0.0)
    return (r, start, "HandyMap door_rooms: 5 x 2.4 m, two rooms joined by a 0.6 m door (2 cm)",
            (), ())


def apartment():
    """10 x 8 m: living room, kitchen, hallway, two bedrooms, bathroom; 0.7-0.9 m doors, furniture."""
    r = _floor(10.0, 8.0)
    o = T
    # South: living room x 0-6 and kitchen x 6-10 below the hallway y 4.5-5.6.
    r.wall_x(o, o + 10.0, o + 4.5, [(o + 3.0, 0.9), (o + 8.0, 0.8)])
    r.wall_y(o, o + 4.5, o + 6.0, [(o + 1.2, 0.8)])
    # North: bedroom x 0-4, bedroom x 4-7.5, bathroom x 7.5-10.
    r.wall_x(o, o + 10.0, o + 5.6, [(o + 2.6, 0.8), (o + 6.9, 0.8), (o + 8.3, 0.7)])
    r.wall_y(o + 5.6, o + 8.0, o + 4.0)
    r.wall_y(o + 5.6, o + 8.0, o + 7.5)
    r.box(o + 0.5, o, o + 2.7, o + 0.9)               # sofa against the south wall
    r.box(o + 1.1, o + 1.7, o + 2.1, o + 2.3)         # coffee table
    r.box(o, o + 2.6, o + 0.4, o + 4.0)               # shelf on the west wall
    r.box(o + 4.6, o + 3.4, o + 5.9, o + 4.1)         # sideboard by the kitchen wall
    r.box(o + 9.4, o + 0.4, o + 10.0, o + 4.0)        # kitchen counter on the east wall
    r.box(o + 7.3, o + 1.8, o + 8.5, o + 2.6)         # kitchen island
    r.box(o + 0.3, o + 6.1, o + 1.7, o + 8.0)         # bed against the north wall
    r.box(o + 3.2, o + 7.4, o + 3.96, o + 8.0)        # wardrobe
    r.box(o + 4.04, o + 6.6, o + 6.0, o + 8.0)        # bed against the west wall
    r.box(o + 9.2, o + 5.64, o + 10.0, o + 7.3)       # bath tub
    start = (o + 3.6, o + 2.6, 0.0)
    return (r, start, "HandyMap apartment: 10 x 8 m flat, six rooms, 0.7-0.9 m doors, furniture "
            "(2 cm)", (), ())


def corridor_loop_large():
    """14 x 10 m: corridors 1.0-1.5 m wide around three blocks (two loops), a niche and a pillar."""
    r = _floor(14.0, 10.0)
    o = T
    r.box(o + 1.0, o + 1.2, o + 6.0, o + 8.6)          # block A (west corridor 1.0, south 1.2)
    r.box(o + 7.3, o + 1.2, o + 12.5, o + 4.5)         # block B (middle corridor 1.3, east 1.5)
    r.box(o + 7.3, o + 5.6, o + 12.5, o + 8.6)         # block C (cross corridor 1.1, north 1.4)
    r.box(o + 5.2, o + 3.0, o + 6.0, o + 3.8, FREE)    # niche into block A
    r.box(o + 13.1, o + 6.6, o + 13.4, o + 6.9)        # pillar in the east corridor
    start = (o + 3.0, o + 0.6, 0.0)
    return (r, start, "HandyMap corridor_loop_large: 14 x 10 m, 1.0-1.5 m corridors around three "
            "blocks (2 cm)", (), ())


def narrow_passages():
    """9 x 6 m: three rooms joined by 0.5 m passages (2.5 robot widths), two of them 1 m long."""
    r = _floor(9.0, 6.0)
    o = T
    r.box(o + 3.0, o, o + 4.0, o + 6.0)                # 1 m thick wall between room A and B/C
    r.box(o + 3.0, o + 4.5, o + 4.0, o + 5.0, FREE)    # A-B passage
    r.box(o + 3.0, o + 1.0, o + 4.0, o + 1.5, FREE)    # A-C passage
    r.wall_x(o + 4.0, o + 9.0, o + 2.9, [(o + 7.25, 0.5)])  # B-C doorway
    r.box(o + 1.2, o + 2.3, o + 1.8, o + 2.9)          # a box in room A
    r.box(o + 5.5, o + 4.0, o + 6.0, o + 4.5)          # boxes in room B leave a 0.5 m gap
    r.box(o + 6.5, o + 4.0, o + 7.0, o + 4.5)
    start = (o + 1.5, o + 4.0, 0.0)
    return (r, start, "HandyMap narrow_passages: 9 x 6 m, three rooms joined by 0.5 m passages "
            "(2 cm)", (), ())


def long_lab():
    """6.3 x 15.7 m lab: benches along both long walls, three islands, a fume hood at the end."""
    r = _floor(6.3, 15.7)
    o = T
    r.box(o, o + 1.5, o + 0.75, o + 6.5)               # west benches, a gap for a sink unit
    r.box(o, o + 7.5, o + 0.75, o + 14.2)
    r.box(o + 5.55, o + 2.5, o + 6.3, o + 15.7)        # east bench
    for y0 in (2.0, 6.5, 11.0):                        # islands, 1.65 m aisles either side
        r.box(o + 2.4, o + y0, o + 3.9, o + y0 + 3.0)
    r.box(o + 1.6, o + 15.0, o + 4.6, o + 15.7)        # fume hood on the north wall
    r.box(o + 4.6, o, o + 6.3, o + 0.6)                # cabinet by the door corner
    start = (o + 1.6, o + 0.9, 1.571)
    return (r, start, "HandyMap long_lab: 6.3 x 15.7 m lab, wall benches and three islands (2 cm)",
            (), ())
