import numpy as np, pinhole
scene = pinhole.Scene.builtin()                      # or Scene.load(path), or Scene().add_mesh(vertices, faces)
out = pinhole.render(scene, pinhole.Camera.auto(), 400, 225, renderer="trace")
ids = np.where(out["instance_id"][..., None] >= 0, (out["instance_id"][..., None] * [97, 57, 31]) % 200 + 55, 0)
pinhole.Render(color=np.hstack([out["color"], ((out["normal"] + 1) * 127.5).astype(np.uint8), ids.astype(np.uint8)])).save("docs/python-example.png")
