"""The choice of one real contact per place a grain touches a facet mesh (yade_scripts/facet_contacts.py)."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from yade_scripts.facet_contacts import Candidate, real_contacts, vertex_adjacency

TOL = 1e-9
# Two triangles of a flat square (sharing the diagonal), and one far away.
SQUARE = np.array(
    [
        [[0, 0, 0], [1, 0, 0], [1, 1, 0]],
        [[0, 0, 0], [1, 1, 0], [0, 1, 0]],
        [[5, 5, 0], [6, 5, 0], [6, 6, 0]],
    ],
    dtype=float,
)


def test_facets_sharing_a_vertex_are_neighbours_and_others_are_not():
    adjacency = vertex_adjacency(SQUARE, TOL)
    assert adjacency[0] == {0, 1} and adjacency[1] == {0, 1} and adjacency[2] == {2}


def test_a_mesh_spanning_a_period_meets_itself_across_the_seam():
    """Triangles at y = -L/2 and y = +L/2 are neighbours across a slab's seam, not without the period."""
    period = 0.04
    left = [[0, -period / 2, 0], [0.01, -period / 2, 0], [0, -period / 4, 0]]
    right = [[0, period / 2, 0], [0.01, period / 2, 0.001], [0, period / 4, 0]]
    mesh = np.array([left, right])
    assert vertex_adjacency(mesh, TOL)[0] == {0}
    assert vertex_adjacency(mesh, TOL, (None, period, None))[0] == {0, 1}


def candidate(key, facet, on_face, depth, point):
    return Candidate(key=key, facet=facet, on_face=on_face, depth=depth, point=np.array(point, dtype=float))


ADJ = vertex_adjacency(SQUARE, TOL)


def test_an_edge_contact_beside_a_neighbours_face_contact_is_not_real():
    face = candidate(10, 0, True, 2e-6, [0.6, 0.3, 0])
    edge = candidate(11, 1, False, 1e-6, [0.5, 0.5, 0])
    assert real_contacts([edge, face], ADJ, TOL) == [face]


def test_identical_edge_contacts_of_two_facets_are_one():
    a = candidate(10, 0, False, 1e-6, [0.5, 0.5, 0])
    b = candidate(11, 1, False, 1e-6, [0.5, 0.5, 0])
    assert real_contacts([b, a], ADJ, TOL) == [a]  # the tie goes to the smaller key


def test_face_contacts_at_one_point_are_one_and_at_two_points_are_two():
    a = candidate(10, 0, True, 1e-6, [0.5, 0.5, 0])
    b = candidate(11, 1, True, 1e-6, [0.5, 0.5, 0])
    assert real_contacts([a, b], ADJ, TOL) == [a]
    far = candidate(12, 2, True, 3e-6, [5.5, 5.2, 0])
    near = candidate(13, 1, True, 2e-6, [0.2, 0.6, 0])
    assert real_contacts([a, far, near], ADJ, TOL) == [far, near, a]  # a concave corner: all real


def test_an_edge_contact_of_a_facet_apart_from_the_others_is_real():
    face = candidate(10, 0, True, 2e-6, [0.6, 0.3, 0])
    apart = candidate(12, 2, False, 1e-6, [5, 5, 0])
    assert real_contacts([face, apart], ADJ, TOL) == [face, apart]


@st.composite
def contact_sets(draw):
    count = draw(st.integers(1, 6))
    return [
        candidate(
            key=k,
            facet=draw(st.integers(0, 2)),
            on_face=draw(st.booleans()),
            depth=draw(st.floats(1e-7, 1e-5)),
            point=[draw(st.sampled_from([0.5, 0.6])), 0.5, 0],
        )
        for k in range(count)
    ]


@given(contact_sets(), st.randoms())
def test_the_choice_does_not_depend_on_the_order_yade_lists_contacts_in(contacts, random):
    shuffled = list(contacts)
    random.shuffle(shuffled)
    chosen = real_contacts(contacts, ADJ, TOL)
    assert [c.key for c in real_contacts(shuffled, ADJ, TOL)] == [c.key for c in chosen]
    assert chosen  # a grain touching the mesh always keeps a contact
    kept_edges = [c for c in chosen if not c.on_face]
    for edge in kept_edges:  # a kept edge or vertex contact has no kept contact on a neighbouring facet
        assert all(k.facet not in ADJ[edge.facet] for k in chosen if k is not edge)


UP = np.array([0.0, 0.0, 1.0])


def test_two_face_contacts_on_one_flat_face_cut_in_two_are_one_and_a_concave_fold_holds_two():
    """An edge contact that its facet's motion made look like a face one sits microns from the real one."""
    real = Candidate(key=10, facet=0, on_face=True, depth=2e-6, point=np.array([0.6, 0.3, 0]), normal=UP)
    lookalike = Candidate(key=11, facet=1, on_face=True, depth=1e-6, point=np.array([0.5, 0.5, 0]), normal=UP)
    assert real_contacts([lookalike, real], ADJ, TOL, parallel_cosine=np.cos(1e-3)) == [real]
    folded = np.array([0.0, np.sin(0.26), np.cos(0.26)])  # 15 degrees
    valley = Candidate(
        key=11, facet=1, on_face=True, depth=1e-6, point=np.array([0.4, 0.6, 0]), normal=folded
    )
    assert real_contacts([valley, real], ADJ, TOL, parallel_cosine=np.cos(1e-3)) == [real, valley]


def test_a_tie_in_depth_goes_to_the_contact_that_is_real_now():
    """Two facets compute one edge's depth a few bits apart: the real one keeps its place."""
    real = candidate(12, 1, False, 1e-6, [0.5, 0.5, 0])
    real = Candidate(**{**real.__dict__, "real_now": True})
    rival = candidate(10, 0, False, 1e-6 + 1e-19, [0.5, 0.5, 0])
    assert real_contacts([rival, real], ADJ, TOL) == [real]
    deeper = candidate(10, 0, False, 1e-6 + 1e-8, [0.5, 0.5, 0])  # deeper by more than the tolerance
    assert real_contacts([deeper, real], ADJ, TOL) == [deeper]
