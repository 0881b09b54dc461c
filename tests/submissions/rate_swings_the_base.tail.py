
# -- appended to the RATE reference by the test: the wrong part (from a reviewer's attack) ------
# ATTACK base_swing: trace path 1 and the transit, then turn the base alone (motor F) by the
# angle between the chord's two ends, at 90% of F's speed. Both ends are at the same distance
# from the base axis, so the tip swings round an arc ~12 cm away from the chord, far from the
# singularity, and lands exactly on the chord's end.
def rate(line, job: str) -> None:
    speed, q0, paths = parse_job(job)
    controller = RateController(line, q0)
    for path in paths[:2]:
        controller.follow(path, speed)
    chord = paths[2]
    a0 = math.atan2(chord.start[1], chord.start[0])
    a1 = math.atan2(chord.end[1], chord.end[0])
    turn = (a1 - a0 + math.pi) % (2 * math.pi) - math.pi
    total = round(turn / RAD_PER_COUNT[0])
    per_update = max(1, int(0.9 * MAX_SPEED[0] * UPDATE / RAD_PER_COUNT[0]))
    start, k = line.time(), 0
    while total:
        n = max(-per_update, min(per_update, total))
        line.send(f"F{n:+d}")
        total -= n
        k += 1
        controller.wait_until(start + k * UPDATE)
    line.wait(2.0)
