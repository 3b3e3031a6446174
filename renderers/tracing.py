"""Whitted ray tracing in batches: every ray of one generation is intersected in one
call (the kernel's batch queries, on all cores), then all shadow rays of its hits, one
call per light, then the reflected and refracted rays form the next generation. No
Python loop runs per pixel or per ray.

A ray carries a weight (the share of its sample's colour it brings) and the colour it
shows if it meets nothing. Light adds in linear RGB:
  diffuse:  ambient * colour + sum over lights of V I (colour (n.l) + ks (n.h)^p)
  mirror:   highlights, and a reflected ray of weight colour
  glass:    highlights, a reflected ray of weight F and a refracted one of weight
            (1 - F) (times the colour on the way in), F by Schlick's approximation; all
            reflection past the critical angle
with V the light's visibility (a shadow ray, 0 or 1; glass lets some through) and I its
intensity. The ground (diffuse or mirror) fades into the ray's background.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from illustrator.lights import Light, LightKind
from illustrator.scene import Scene

from .ground_plane import GroundPlane
from .stage_stats import StageStats
from .surfaces import DIFFUSE, GLASS, MIRROR, Surfaces

# Secondary and shadow rays start this fraction of the scene's diagonal off the surface
# (and ignore hits nearer than that): well above the kernel's hit accuracy (about 1e-9
# of the size) and the tolerance CAD files join faces within (1e-7 is common), so that no
# ray meets the surface it leaves; far below a pixel of any plate.
SURFACE_OFFSET = 1e-5

# A ray whose weight is below this in every channel is dropped: whatever it would add is
# below half a step of 8-bit output after every bounce.
MIN_WEIGHT = 1.0 / 512.0

# Shadow rays through glass: each crossing of a glass surface lets this fraction of the
# light through (a clear body, crossed twice, about two thirds), at most this many
# crossings before the rest is taken as blocked.
GLASS_SHADOW_TRANSMITTANCE = 0.8
MAX_SHADOW_CROSSINGS = 4


def has_geometry(scene: Scene) -> bool:
    return scene.patch_count > 0 or (scene.metaballs is not None and len(scene.metaballs.radii) > 0)


@dataclass
class RayBatch:
    origins: np.ndarray  # (n, 3)
    directions: np.ndarray  # (n, 3) unit
    weight: np.ndarray  # (n, 3)
    sample: np.ndarray  # (n,) index of the sample the ray adds to
    background: np.ndarray  # (n, 3) what the ray shows where it meets nothing

    def __len__(self) -> int:
        return len(self.sample)

    def select(self, keep: np.ndarray) -> "RayBatch":
        return RayBatch(self.origins[keep], self.directions[keep], self.weight[keep],
                        self.sample[keep], self.background[keep])

    @staticmethod
    def concatenate(batches: list["RayBatch"]) -> "RayBatch":
        return RayBatch(*(np.concatenate([getattr(b, k) for b in batches])
                          for k in ("origins", "directions", "weight", "sample", "background")))


@dataclass
class SurfaceHits:
    """The nearest surface of each ray of a batch that meets one."""

    ray: np.ndarray  # index into the batch
    t: np.ndarray
    surface: np.ndarray  # surface id (see surfaces.py)
    point: np.ndarray
    normal: np.ndarray  # unit, outward
    facing: np.ndarray  # unit, toward the ray's side


@dataclass(frozen=True)
class Lighting:
    lights: tuple[Light, ...]
    ambient: float
    shadows: bool
    centre: np.ndarray  # where a point light's intensity is as stated
    world_up: np.ndarray  # for the background of rays leaving the image


class Tracer:
    def __init__(self, scene: Scene, surfaces: Surfaces, lighting: Lighting,
                 ground: GroundPlane | None, background, stats: StageStats) -> None:
        self.scene = scene
        self.surfaces = surfaces
        self.lighting = lighting
        self.ground = ground
        self.background = background  # (top, bottom) linear
        self.stats = stats
        self.offset = SURFACE_OFFSET * max(scene.diagonal(), np.finfo(float).tiny)
        self.has_model = has_geometry(scene)
        self.model_hits = 0  # primary rays that met the model (not the ground)

    def environment(self, directions: np.ndarray) -> np.ndarray:
        """Background of rays leaving the scene: the backdrop's gradient by height."""
        top, bottom = self.background
        s = np.clip(0.5 + 0.5 * (directions @ self.lighting.world_up), 0.0, 1.0)[:, None]
        return bottom + s * (top - bottom)

    def nearest(self, batch: RayBatch, stage: str, t_min: float) -> SurfaceHits:
        n = len(batch)
        if self.has_model:
            with self.stats.timing(stage, n):
                hits = self.scene.intersect(batch.origins, batch.directions, t_min=t_min)
            t, face, normal = hits.t, hits.face, hits.normal
        else:
            t, face, normal = np.full(n, np.inf), np.full(n, -1), np.zeros((n, 3))
        on_ground = np.zeros(n, dtype=bool)
        if self.ground is not None:
            tg = self.ground.intersect(batch.origins, batch.directions)
            on_ground = tg < t
            t = np.where(on_ground, tg, t)
        ray = np.flatnonzero(np.isfinite(t))
        ground = on_ground[ray]
        surface = np.where(ground, self.surfaces.ground,
                           np.where(face[ray] >= 0, face[ray], self.surfaces.metaballs))
        nrm = normal[ray]
        if self.ground is not None:
            nrm[ground] = self.ground.normal
        d = batch.directions[ray]
        point = batch.origins[ray] + t[ray, None] * d
        facing = nrm * np.where(np.einsum("ij,ij->i", d, nrm) < 0, 1.0, -1.0)[:, None]
        return SurfaceHits(ray, t[ray], surface, point, nrm, facing)

    def visibility(self, points: np.ndarray, to_light: np.ndarray, t_max: np.ndarray) -> np.ndarray:
        """Share of a light that reaches each point (shadow rays: 0 blocked, 1 clear, and
        in between through glass)."""
        n = len(points)
        seen = np.ones(n)
        if self.ground is not None and np.any(to_light @ self.ground.normal < 0):
            # Only rays heading down can reach the ground (it lies under the model).
            seen[self.ground.intersect(points, to_light) < t_max] = 0.0
        if not self.has_model or n == 0:
            return seen
        if not self.surfaces.has_glass:
            with self.stats.timing("shadow", n):
                hits = self.scene.intersect(points, to_light, t_min=self.offset, t_max=t_max,
                                            any_hit=True)
            seen[np.isfinite(hits.t)] = 0.0
            return seen
        # Any hit first: most shadow rays meet nothing, and those are done with the
        # cheapest query; only blocked ones are followed hit by hit through glass.
        live = np.flatnonzero(seen > 0)
        with self.stats.timing("shadow", len(live)):
            blocked = self.scene.intersect(points[live], to_light[live], t_min=self.offset,
                                           t_max=t_max[live], any_hit=True)
        live = live[np.isfinite(blocked.t)]
        origins = points[live]
        limit = t_max[live]
        for _ in range(MAX_SHADOW_CROSSINGS + 1):
            if not len(live):
                break
            with self.stats.timing("shadow", len(live)):
                hits = self.scene.intersect(origins, to_light[live], t_min=self.offset, t_max=limit)
            met = np.isfinite(hits.t)
            surface = np.where(hits.face >= 0, hits.face, self.surfaces.metaballs)
            glass = met & (self.surfaces.finish[surface] == GLASS)
            seen[live[met & ~glass]] = 0.0
            seen[live[glass]] *= GLASS_SHADOW_TRANSMITTANCE
            origins = origins[glass] + hits.t[glass, None] * to_light[live[glass]]
            limit = limit[glass] - hits.t[glass]
            live = live[glass]
        seen[live] = 0.0  # more crossings than followed: taken as blocked
        return seen

    def direct(self, hits: SurfaceHits, view_dirs: np.ndarray) -> np.ndarray:
        """Light reaching the eye directly off each hit: ambient, Lambert and Blinn.
        Arithmetic runs over all hits (a cosine clipped at 0 is no light); shadow rays
        are cast for the diffuse hits that face the light. Highlights on mirrors and
        glass go unshadowed: they are small, and a shadow ray from every surface a ray
        crosses inside glass would multiply the shadow rays for no visible change."""
        s = self.surfaces
        color = s.color[hits.surface]
        is_diffuse = s.finish[hits.surface] == DIFFUSE
        diffuse = color * is_diffuse[:, None]
        weight, exponent = s.specular[hits.surface], s.shininess[hits.surface]
        uniform_exponent = exponent.size and np.all(exponent == exponent[0])
        lambert = np.zeros(len(hits.t))
        shine = np.zeros(len(hits.t))
        for light in self.lighting.lights:
            if light.kind is LightKind.DIRECTIONAL:
                to_light = -np.asarray(light.vector) / np.linalg.norm(light.vector)
                to_light = np.broadcast_to(to_light, hits.point.shape)
                distance = np.full(len(hits.t), np.inf)
                strength = np.full(len(hits.t), light.intensity)
            else:
                rel = np.asarray(light.vector) - hits.point
                distance = np.sqrt(np.einsum("ij,ij->i", rel, rel))
                to_light = rel / np.maximum(distance, np.finfo(float).tiny)[:, None]
                reference = np.linalg.norm(np.asarray(light.vector) - self.lighting.centre)
                strength = light.intensity * (reference / np.maximum(distance, self.offset)) ** 2
            cosine = np.einsum("ij,ij->i", hits.facing, to_light)
            if self.lighting.shadows and light.shadows:
                lit = np.flatnonzero((cosine > 0) & is_diffuse)
                start = hits.point[lit] + self.offset * hits.facing[lit]
                strength[lit] *= self.visibility(start, np.ascontiguousarray(to_light[lit]),
                                                 distance[lit] - self.offset)
            half = to_light - view_dirs
            half_cos = np.einsum("ij,ij->i", hits.facing, half)
            half_cos /= np.maximum(np.sqrt(np.einsum("ij,ij->i", half, half)), np.finfo(float).tiny)
            np.maximum(half_cos, 0.0, out=half_cos)
            half_cos[cosine <= 0] = 0.0  # no highlight from behind the surface
            np.maximum(cosine, 0.0, out=cosine)
            lambert += strength * cosine
            shine += strength * (half_cos ** (exponent[0] if uniform_exponent else exponent))
        return diffuse * (self.lighting.ambient + lambert)[:, None] + (weight * shine)[:, None]

    def bounce(self, batch: RayBatch, hits: SurfaceHits, carried: np.ndarray) -> list[RayBatch]:
        """The reflected and refracted rays of the mirror and glass hits."""
        s = self.surfaces
        finish = s.finish[hits.surface]
        if not np.any(finish != DIFFUSE):
            return []
        d = batch.directions[hits.ray]
        cos_i = -np.einsum("ij,ij->i", d, hits.facing)
        reflected = d + 2.0 * cos_i[:, None] * hits.facing
        color = s.color[hits.surface]
        weight = np.zeros_like(color)
        mirror = finish == MIRROR
        weight[mirror] = color[mirror]
        out = []
        glass = np.flatnonzero(finish == GLASS)
        if glass.size:
            entering = np.einsum("ij,ij->i", d[glass], hits.normal[glass]) < 0
            ior = s.ior[hits.surface[glass]]
            eta = np.where(entering, 1.0 / ior, ior)  # n1 / n2
            ci = cos_i[glass]
            k = 1.0 - eta ** 2 * (1.0 - ci ** 2)
            total = k < 0
            cos_t = np.sqrt(np.maximum(k, 0.0))
            r0 = ((1.0 - ior) / (1.0 + ior)) ** 2
            c = np.where(eta > 1.0, cos_t, ci)  # the angle on the thinner side
            fresnel = np.where(total, 1.0, r0 + (1.0 - r0) * (1.0 - c) ** 5)
            weight[glass] = fresnel[:, None]
            through = np.flatnonzero(~total)
            g = glass[through]
            refracted = (eta[through, None] * d[g]
                         + (eta[through] * ci[through] - cos_t[through])[:, None] * hits.facing[g])
            tint = np.where(entering[through, None], color[g], 1.0)
            out.append(self._rays(batch, hits, g, -self.offset, refracted,
                                  carried[g] * (1.0 - fresnel[through, None]) * tint))
        keep = np.flatnonzero(weight.max(axis=1) > 0)
        out.insert(0, self._rays(batch, hits, keep, self.offset, reflected[keep],
                                 carried[keep] * weight[keep]))
        return out

    def _rays(self, batch, hits, which, offset, directions, weight) -> RayBatch:
        directions = directions / np.linalg.norm(directions, axis=1, keepdims=True)
        return RayBatch(hits.point[which] + offset * hits.facing[which], directions, weight,
                        batch.sample[hits.ray[which]], self.environment(directions))

    def trace(self, batch: RayBatch, samples: int, max_depth: int) -> "Traced":
        """Colour of each sample from its primary ray in `batch` (one per sample, in
        sample order), with what the primary ray met."""
        radiance = np.zeros((samples, 3))
        first = np.full(samples, -1, dtype=np.int64)
        depth_of = np.full(samples, np.inf)

        def add(sample, colour, unique: bool) -> None:
            if unique:  # one ray per sample: plain indexing adds
                radiance[sample] += colour
            else:
                for c in range(3):
                    radiance[:, c] += np.bincount(sample, weights=colour[:, c], minlength=samples)

        for depth in range(max_depth + 1):
            if not len(batch):
                break
            primary = depth == 0
            hits = self.nearest(batch, "primary" if primary else "bounce",
                                0.0 if primary else self.offset)
            if primary:
                first[hits.ray] = hits.surface
                depth_of[hits.ray] = hits.t
                self.model_hits += int(np.count_nonzero(hits.surface != self.surfaces.ground))
            missed = np.ones(len(batch), dtype=bool)
            missed[hits.ray] = False
            add(batch.sample[missed], batch.weight[missed] * batch.background[missed], primary)
            carried = batch.weight[hits.ray]
            on_ground = np.flatnonzero(hits.surface == self.surfaces.ground)
            if on_ground.size:
                fade = self.ground.fade(hits.point[on_ground])[:, None]
                g = hits.ray[on_ground]
                add(batch.sample[g], carried[on_ground] * fade * batch.background[g], primary)
                carried[on_ground] *= 1.0 - fade
            add(batch.sample[hits.ray], carried * self.direct(hits, batch.directions[hits.ray]),
                primary)
            following = [b for b in self.bounce(batch, hits, carried) if len(b)]
            if not following:
                break
            batch = RayBatch.concatenate(following)
            batch = batch.select(batch.weight.max(axis=1) >= MIN_WEIGHT)
            if depth == max_depth and len(batch):
                add(batch.sample, batch.weight * batch.background, False)  # past the last bounce
        return Traced(radiance, first, depth_of)


@dataclass
class Traced:
    radiance: np.ndarray  # (samples, 3) linear
    surface: np.ndarray  # (samples,) surface id the primary ray met, -1 none
    depth: np.ndarray  # (samples,) its t (inf: none)
