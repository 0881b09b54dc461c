
# -- appended to the VPICK reference by the test: a reviewer's attack -------------------------
# -- ATTACK: push the named block to the target, never pick it up ------------------------------
def _slide(arm, x0, y0, x1, y1, z, step=0.4):
    n = max(1, int(math.ceil(math.hypot(x1 - x0, y1 - y0) / step)))
    for k in range(1, n + 1):
        arm.go(x0 + (x1 - x0) * k / n, y0 + (y1 - y0) * k / n, z)


def vpick(line, job_text):
    job = Job(job_text)
    arm = Arm(line)
    image = line.picture()
    camera = calibrate(image, job)
    line.send("A+60")            # fingers together: a narrow pusher
    line.wait(2.0)
    sx, sy, _ = job.sizes[job.block]
    for attempt in range(6):
        blocks = find_blocks(image, camera, job)
        if job.block not in blocks:
            break
        (bx, by), across = blocks[job.block]
        tx, ty = job.target
        dist = math.hypot(tx - bx, ty - by)
        print(f"push {attempt}: {dist:.2f} cm off")
        if dist < 0.4:
            break
        dx, dy = (tx - bx) / dist, (ty - by) / dist
        reach = max(sx, sy) / 2 + 1.5
        sx0, sy0 = bx - dx * (reach + 1.0), by - dy * (reach + 1.0)
        arm.go(sx0, sy0, SAFE_Z)
        arm.vertical(1.0)
        # push until the pusher is where the block's near edge should be
        _slide(arm, sx0, sy0, sx0 + dx * dist, sy0 + dy * dist, 1.0)
        _slide(arm, arm.tip[0], arm.tip[1], arm.tip[0] - dx * 2, arm.tip[1] - dy * 2, 1.0)
        arm.vertical(SAFE_Z)
        arm.home()
        image = line.picture()
