"""The parameter-table helpers of the contract (no rclpy)."""
import math

from hypothesis import given, strategies as st

from auv_msgs_py.param_table import (auto_or_number, bound_problem, check_value, flatten,
                                     is_auto_row)


def test_flatten_gives_dotted_names_of_nested_groups():
    tree = {'omega_c': 0.3, 'pid': {'kpz': 1.0, 'inner': {'kp': 2}}, 'td': 'fhan', 'gains': [1, 2]}
    assert flatten(tree) == {'omega_c': 0.3, 'pid.kpz': 1.0, 'pid.inner.kp': 2, 'td': 'fhan',
                             'gains': [1, 2]}
    assert flatten({'a': {}}) == {}
    assert flatten({'x': 1}, 'ns.') == {'ns.x': 1}


AUTO_ROW = ('omega_c', 'auto', 'omega_c [rad/s]: auto or a number', None, None, False)


def test_check_value_takes_auto_or_a_number_for_an_auto_row():
    assert is_auto_row(AUTO_ROW) and not is_auto_row(('x', 0.0, 'x [s]', None, None, False))
    assert check_value(AUTO_ROW, 'auto') == ('auto', None)
    assert check_value(AUTO_ROW, 0.0) == (0.0, None)          # 0 is a value, not "derived"
    value, problem = check_value(AUTO_ROW, 3)
    assert (value, problem) == (3.0, None) and isinstance(value, float)
    value, problem = check_value(AUTO_ROW, 'nan')             # as rcl reads -p omega_c:=nan
    assert problem == 'nan is not finite (expected auto or a finite number)'
    assert check_value(AUTO_ROW, 'fast')[1] == \
        "expected auto or a finite number [rad/s], got 'fast'"
    assert check_value(AUTO_ROW, True)[1] == 'expected auto or a finite number [rad/s], got True'
    ranged = ('k', 'auto', 'k [1/s]', 0.0, 2.0, False)
    assert check_value(ranged, 3.0)[1] == '3 is outside the allowed range [0, 2] 1/s'
    assert check_value(ranged, 'auto') == ('auto', None)


@given(st.one_of(st.floats(), st.integers(), st.integers(min_value=2**1023, max_value=2**1100),
                 st.booleans(), st.none(), st.text(max_size=8),
                 st.lists(st.floats(), max_size=2)))
def test_auto_or_number_accepts_exactly_auto_and_finite_numbers(value):
    held, problem = auto_or_number(value)
    number = isinstance(value, (int, float)) and not isinstance(value, bool)
    try:  # an integer beyond the doubles (10**400) reads as infinity, as rcl reads -p x:=1e400
        double = float(value) if number else math.nan
    except OverflowError:
        double = math.inf
    ok = value == 'auto' or (number and math.isfinite(double))
    assert (problem is None) == ok, (value, problem)
    if ok and value != 'auto':  # held as the double nearest (an int beyond 2**53 rounds)
        assert isinstance(held, float) and held == double
    if number and not ok:
        assert problem.endswith(' is not finite (expected auto or a finite number)')
    # the command line's check (check_value) and the node's (auto_or_number) agree on values
    # that are not text
    if not isinstance(value, str):
        assert (check_value(AUTO_ROW, value)[1] is None) == ok


def test_bound_problem_owns_exactly_non_finite_and_out_of_range_numbers():
    plain = ('dt', 0.01, 'dt [s]: integration step', 1e-4, 0.1, True)
    assert bound_problem(plain, 0.02) is None
    assert bound_problem(plain, 1.0) == '1 is outside the allowed range [0.0001, 0.1] s'
    assert bound_problem(plain, math.nan) == 'nan is not finite'
    assert bound_problem(plain, 10**400) == 'inf is not finite'     # a YAML integer beyond doubles
    assert bound_problem(plain, 'fast') is None                      # a type problem: rclpy's
    assert bound_problem(plain, True) is None
    ranged = ('omega_c', 'auto', 'omega_c [rad/s]', 0.001, 100.0, False)
    assert bound_problem(ranged, 150) == '150 is outside the allowed range [0.001, 100] rad/s'
    assert bound_problem(ranged, math.inf) == \
        'inf is not finite (expected auto or a finite number)'
    assert bound_problem(ranged, 0.3) is None and bound_problem(ranged, 'auto') is None


@given(st.one_of(st.floats(), st.integers(), st.booleans(), st.none(), st.text(max_size=4)))
def test_bound_problem_is_check_values_problem_for_every_out_of_bounds_number(value):
    row = ('k', 1.0, 'k [1/s]', -2.0, 2.0, False)
    problem = bound_problem(row, value)
    numeric = isinstance(value, (int, float)) and not isinstance(value, bool)
    if problem is not None:
        assert numeric and problem == check_value(row, value)[1]
    elif numeric:
        assert check_value(row, value)[1] is None
