"""The scene graph of `pinhole.pyrender`: `Node` and `Scene`, with
pyrender 0.1.45's semantics (a node's matrix is parent-from-node, poses are
node-to-world, camera poses camera-to-world looking down −z). Pure Python and
numpy; `_render` turns a `Scene` into a `pinhole.Scene` when it renders."""

from __future__ import annotations

import numpy as np

from ._objects import (
    Camera,
    DirectionalLight,
    Light,
    Mesh,
    PointLight,
    SpotLight,
    _Bounded,
    _corners,
    _unsupported,
    format_color_vector,
)


def _quaternion_matrix(q_xyzw):
    """The 3×3 rotation of the unit quaternion (x, y, z, w)."""
    x, y, z, w = (float(c) for c in q_xyzw)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def _matrix_quaternion(r):
    """The unit quaternion (x, y, z, w), w ≥ 0, of a 3×3 rotation."""
    t = np.trace(r)
    if t > 0:
        s = 2.0 * np.sqrt(t + 1.0)
        q = [(r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s, s / 4]
    else:
        i = int(np.argmax(np.diag(r)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(max(1.0 + r[i, i] - r[j, j] - r[k, k], 1e-300))
        q = [0.0, 0.0, 0.0, (r[k, j] - r[j, k]) / s]
        q[i] = s / 4
        q[j] = (r[j, i] + r[i, j]) / s
        q[k] = (r[k, i] + r[i, k]) / s
    q = np.array(q)
    if q[3] < 0:
        q = -q
    return q / np.linalg.norm(q)


class Node:
    """A node of the scene graph: an optional mesh, camera or light, a
    local transform (`matrix`, or `translation`, `rotation` as a unit
    quaternion (x, y, z, w) and `scale`) and `children`."""

    def __init__(
        self,
        name=None,
        camera=None,
        children=None,
        skin=None,
        matrix=None,
        mesh=None,
        rotation=None,
        scale=None,
        translation=None,
        weights=None,
        light=None,
    ):
        if skin is not None:
            _unsupported("Node(skin=...): skinning", "pose the mesh's vertices yourself")
        if weights is not None:
            _unsupported("Node(weights=...): morph targets", "pass the morphed positions")
        self._matrix = None
        self._translation = np.zeros(3)
        self._rotation = np.array([0.0, 0.0, 0.0, 1.0])
        self._scale = np.ones(3)
        if matrix is None:
            self.rotation = np.array([0.0, 0.0, 0.0, 1.0]) if rotation is None else rotation
            self.translation = np.zeros(3) if translation is None else translation
            self.scale = np.ones(3) if scale is None else scale
        else:
            self.matrix = matrix
        self.name = name
        self.camera = camera
        self.children = [] if children is None else children
        self.skin = None
        self.mesh = mesh
        self.weights = None
        self.light = light

    @property
    def name(self):
        """str : The node's name, or None."""
        return self._name

    @name.setter
    def name(self, value):
        self._name = None if value is None else str(value)

    @property
    def camera(self):
        """Camera : The node's camera, or None."""
        return self._camera

    @camera.setter
    def camera(self, value):
        if value is not None and not isinstance(value, Camera):
            raise TypeError("Value must be a camera")
        self._camera = value

    @property
    def mesh(self):
        """Mesh : The node's mesh, or None."""
        return self._mesh

    @mesh.setter
    def mesh(self, value):
        if value is not None and not isinstance(value, Mesh):
            raise TypeError("Value must be a mesh")
        self._mesh = value

    @property
    def light(self):
        """Light : The node's light, or None."""
        return self._light

    @light.setter
    def light(self, value):
        if value is not None and not isinstance(value, Light):
            raise TypeError("Value must be a light")
        self._light = value

    @property
    def children(self):
        """list of Node : The child nodes."""
        return self._children

    @children.setter
    def children(self, value):
        self._children = value

    @property
    def rotation(self):
        """(4,) float : The rotation as a unit quaternion (x, y, z, w)."""
        return self._rotation

    @rotation.setter
    def rotation(self, value):
        value = np.asanyarray(value)
        if value.shape != (4,):
            raise ValueError("Quaternion must be a (4,) vector")
        if abs(np.linalg.norm(value) - 1.0) > 1e-3:
            raise ValueError("Quaternion must have norm == 1.0")
        self._rotation = value
        self._matrix = None

    @property
    def translation(self):
        """(3,) float : The translation."""
        return self._translation

    @translation.setter
    def translation(self, value):
        value = np.asanyarray(value)
        if value.shape != (3,):
            raise ValueError("Translation must be a (3,) vector")
        self._translation = value
        self._matrix = None

    @property
    def scale(self):
        """(3,) float : The scale along each axis."""
        return self._scale

    @scale.setter
    def scale(self, value):
        value = np.asanyarray(value)
        if value.shape != (3,):
            raise ValueError("Scale must be a (3,) vector")
        self._scale = value
        self._matrix = None

    @property
    def matrix(self):
        """(4, 4) float : The local transform, parent-from-node (a copy)."""
        if self._matrix is None:
            m = np.eye(4)
            m[:3, :3] = _quaternion_matrix(self._rotation) * np.asarray(self._scale, float)
            m[:3, 3] = self._translation
            self._matrix = m
        return self._matrix.copy()

    @matrix.setter
    def matrix(self, value):
        value = np.asanyarray(value)
        if value.shape != (4, 4):
            raise ValueError("Matrix must be a 4x4 numpy ndarray")
        if not np.allclose(value[3, :], [0.0, 0.0, 0.0, 1.0]):
            raise ValueError("Bottom row of matrix must be [0,0,0,1]")
        scale = np.linalg.norm(value[:3, :3], axis=0)
        self._rotation = _matrix_quaternion(value[:3, :3] / np.where(scale == 0, 1, scale))
        self._scale = scale
        self._translation = value[:3, 3]
        self._matrix = value

    def _local(self):
        """The local matrix without copying (read only)."""
        if self._matrix is None:
            self.matrix  # noqa: B018 - builds it
        return self._matrix


class Scene(_Bounded):
    """A scene: nodes holding meshes, cameras and lights, a background
    colour `bg_color` (RGBA in [0, 1], default opaque white) and an
    `ambient_light` (RGB, default black), as pyrender's."""

    def __init__(self, nodes=None, bg_color=None, ambient_light=None, name=None):
        self.bg_color = bg_color
        self.ambient_light = ambient_light
        self.name = name
        self._nodes = {}  # insertion-ordered set
        self._parent = {}
        self._main_camera_node = None
        self._version = 0
        if nodes:
            parent = {n: None for n in nodes}
            for n in nodes:
                for c in n.children:
                    if parent.get(c) is not None:
                        raise ValueError("Nodes may not have more than one parent")
                    parent[c] = n
            for n, p in parent.items():
                if p is None:
                    self.add_node(n)

    @property
    def name(self):
        """str : The scene's name, or None."""
        return self._name

    @name.setter
    def name(self, value):
        self._name = None if value is None else str(value)

    @property
    def bg_color(self):
        """(4,) float32 : The background colour, RGBA."""
        return self._bg_color

    @bg_color.setter
    def bg_color(self, value):
        self._bg_color = np.ones(4, np.float32) if value is None else format_color_vector(value, 4)

    @property
    def ambient_light(self):
        """(3,) float32 : The ambient light, RGB."""
        return self._ambient_light

    @ambient_light.setter
    def ambient_light(self, value):
        self._ambient_light = (
            np.zeros(3, np.float32) if value is None else format_color_vector(value, 3)
        )

    @property
    def nodes(self):
        """set of Node : Every node of the scene."""
        return set(self._nodes)

    def _of(self, what):
        return set(n for n in self._nodes if what(n))

    @property
    def mesh_nodes(self):
        """set of Node : The nodes with a mesh."""
        return self._of(lambda n: n.mesh is not None)

    @property
    def meshes(self):
        """set of Mesh : The meshes."""
        return set(n.mesh for n in self.mesh_nodes)

    @property
    def camera_nodes(self):
        """set of Node : The nodes with a camera."""
        return self._of(lambda n: n.camera is not None)

    @property
    def cameras(self):
        """set of Camera : The cameras."""
        return set(n.camera for n in self.camera_nodes)

    @property
    def light_nodes(self):
        """set of Node : The nodes with a light."""
        return self._of(lambda n: n.light is not None)

    @property
    def lights(self):
        """set of Light : The lights."""
        return set(n.light for n in self.light_nodes)

    @property
    def point_light_nodes(self):
        """set of Node : The nodes with a point light."""
        return self._of(lambda n: isinstance(n.light, PointLight))

    @property
    def spot_light_nodes(self):
        """set of Node : The nodes with a spot light."""
        return self._of(lambda n: isinstance(n.light, SpotLight))

    @property
    def directional_light_nodes(self):
        """set of Node : The nodes with a directional light."""
        return self._of(lambda n: isinstance(n.light, DirectionalLight))

    @property
    def point_lights(self):
        """set of PointLight : The point lights."""
        return set(n.light for n in self.point_light_nodes)

    @property
    def spot_lights(self):
        """set of SpotLight : The spot lights."""
        return set(n.light for n in self.spot_light_nodes)

    @property
    def directional_lights(self):
        """set of DirectionalLight : The directional lights."""
        return set(n.light for n in self.directional_light_nodes)

    @property
    def main_camera_node(self):
        """Node : The camera node rendered from (the first camera added)."""
        return self._main_camera_node

    @main_camera_node.setter
    def main_camera_node(self, value):
        if value not in self._nodes:
            raise ValueError("New main camera node must already be in scene")
        self._main_camera_node = value

    @property
    def bounds(self):
        """(2, 3) float : The world-space box around every mesh."""
        corners = []
        for n in self._nodes:
            if n.mesh is None:
                continue
            c = _corners(n.mesh.bounds)
            pose = self.get_pose(n)
            corners.append(c @ pose[:3, :3].T + pose[:3, 3])
        if not corners:
            return np.zeros((2, 3))
        c = np.vstack(corners)
        return np.array([c.min(axis=0), c.max(axis=0)])

    def add(self, obj, name=None, pose=None, parent_node=None, parent_name=None):
        """Adds a Mesh, Light or Camera on a new node posed by `pose`
        (node-to-parent, 4×4) under `parent_node` (or the node named
        `parent_name`); returns the node."""
        if isinstance(obj, Mesh):
            node = Node(name=name, matrix=pose, mesh=obj)
        elif isinstance(obj, Light):
            node = Node(name=name, matrix=pose, light=obj)
        elif isinstance(obj, Camera):
            node = Node(name=name, matrix=pose, camera=obj)
        else:
            raise TypeError("Unrecognized object type")
        if parent_node is None and parent_name is not None:
            found = self.get_nodes(name=parent_name)
            if len(found) != 1:
                raise ValueError(
                    f"{'No' if not found else 'More than one'} parent node with name {parent_name} found"
                )
            parent_node = next(iter(found))
        self.add_node(node, parent_node=parent_node)
        return node

    def add_node(self, node, parent_node=None):
        """Adds `node` (and its children) under `parent_node` (None: the
        world)."""
        if node in self._nodes:
            raise ValueError("Node already in scene")
        if parent_node is not None and parent_node not in self._nodes:
            raise ValueError("Parent node must already be in scene")
        self._nodes[node] = None
        self._parent[node] = parent_node
        if parent_node is not None and node not in parent_node.children:
            parent_node.children.append(node)
        if node.camera is not None and self._main_camera_node is None:
            self._main_camera_node = node
        self._version += 1
        for child in node.children:
            self.add_node(child, node)

    def has_node(self, node):
        """Whether `node` is in the scene."""
        return node in self._nodes

    def get_nodes(self, node=None, name=None, obj=None, obj_name=None):
        """The set of nodes that are `node`, are named `name`, hold `obj`
        or hold an object named `obj_name` (all given criteria at once)."""
        if node is not None:
            return {node} if node in self._nodes else set()
        found = set(self._nodes)
        if name is not None:
            found = {n for n in found if n.name == name}
        if obj is not None:
            found = {n for n in found if obj in (n.mesh, n.camera, n.light)}
        if obj_name is not None:
            found = {
                n
                for n in found
                if any(o is not None and o.name == obj_name for o in (n.mesh, n.camera, n.light))
            }
        return found

    def remove_node(self, node):
        """Removes `node` and everything below it."""
        if node not in self._nodes:
            raise ValueError("Node must already be in scene")
        parent = self._parent[node]
        self._remove(node)
        if parent is not None and node in parent.children:
            parent.children.remove(node)

    def _remove(self, node):
        for child in node.children:
            if child in self._nodes:
                self._remove(child)
        del self._nodes[node]
        del self._parent[node]
        self._version += 1
        if self._main_camera_node is node:
            cams = [n for n in self._nodes if n.camera is not None]
            self._main_camera_node = cams[0] if cams else None

    def get_pose(self, node):
        """The node-to-world transform of `node` (4×4)."""
        if node not in self._nodes:
            raise ValueError("Node must already be in scene")
        pose = node._local()
        p = self._parent[node]
        while p is not None:
            pose = p._local() @ pose
            p = self._parent[p]
        return np.array(pose, dtype=float)

    def set_pose(self, node, pose):
        """Sets the local transform of `node` (parent-from-node)."""
        if node not in self._nodes:
            raise ValueError("Node must already be in scene")
        node.matrix = np.asanyarray(pose)

    def clear(self):
        """Removes every node."""
        self._nodes = {}
        self._parent = {}
        self._main_camera_node = None
        self._version += 1

    @staticmethod
    def from_trimesh_scene(trimesh_scene, bg_color=None, ambient_light=None):
        """A scene with a node for each geometry instance of a
        `trimesh.Scene`."""
        meshes = {k: Mesh.from_trimesh(g) for k, g in trimesh_scene.geometry.items()}
        scene = Scene(bg_color=bg_color, ambient_light=ambient_light)
        for name in trimesh_scene.graph.nodes_geometry:
            pose, geom = trimesh_scene.graph[name]
            scene.add(meshes[geom], pose=pose)
        return scene
