import os
from pathlib import Path

os.environ.setdefault("HBJAX_SMALL", "1")  # notebooks and studies use their small CI settings

# One persistent compilation cache for the whole run, set before jax is imported: both xdist workers, the
# notebook kernels and the CLI subprocesses inherit it, so a program that several tests (or a test and a
# notebook) compile with the same shapes goes through XLA once. Tests of cold starts set their own folder.
_CACHE = Path(__file__).resolve().parent.parent / ".pytest_cache" / "jax-compilation"
os.environ.setdefault("HBJAX_CACHE_DIR", str(_CACHE))
os.environ.setdefault("JAX_COMPILATION_CACHE_DIR", os.environ["HBJAX_CACHE_DIR"])
os.environ.setdefault("JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS", "0")
os.environ.setdefault("JAX_PERSISTENT_CACHE_MIN_ENTRY_SIZE_BYTES", "-1")

import jax  # noqa: E402

jax.config.update("jax_enable_x64", True)


import pytest  # noqa: E402


@pytest.fixture(autouse=True, scope="module")
def _release_compiled_programs():
    """Drop every in-memory executable after each test module: a worker otherwise holds all the programs of
    every module it ran (GBs of JIT code by the end of the run); later modules that need one again load it
    from the run's persistent cache above."""
    yield
    jax.clear_caches()


#: the tests ``make test-fast`` leaves out besides those marked ``@pytest.mark.slow`` in their files: every test of
#: the fast lane over 4 s of CPU, measured one by one in one process (2026-12-25, main b2d04cc + issue 28's house
#: branch; the CPU of the process and its children, setup and teardown included), but the cheapest of each file,
#: so that the lane stays within ~8 min of one core (it measured 3.9 min of CPU over 462 tests) and still runs
#: at least one test of every file; tests/test_imports.py loads every module. A name without ``[...]`` covers all
#: its parametrisations. Kept here, not in the files, so that the list is one place to tune (and the files of
#: the other issues of that round stay untouched).
SLOW = {
    "tests/test_lap_joint.py::test_epmc_equals_forced_response_at_phase_resonance",
    "tests/test_peace03.py::test_mode_5_modes_H11_exact_element_against_nlvib",
    "tests/test_aot.py::test_a_compile_switch_keys_other_executables",
    "tests/test_bifurcation.py::test_batched_switches_equal_single_switches_and_the_halves_are_mirror_images",
    "tests/test_bifurcation.py::test_fold_curve_reproduces_the_single_harmonic_duffing_cusp",
    "tests/test_bifurcation.py::test_neimark_sacker_at_a_combination_resonance_matches_monodromy",
    "tests/test_bifurcation.py::test_period_doubling_of_the_mathieu_duffing_oscillator_at_the_mathieu_tongue",
    "tests/test_bifurcation.py::test_switch_branch_follows_the_asymmetric_branch_verified_by_time_integration",
    "tests/test_bifurcation.py::test_symmetric_pitchfork_detected_and_located",
    "tests/test_condense.py::test_auto_condenses_structures_only",
    "tests/test_condense.py::test_condensed_frf_points_solve_the_full_problem",
    "tests/test_condense.py::test_gradient_through_a_condensed_solve_is_finite_differences",
    "tests/test_contact.py::test_equals_sequential_march[0-0.3-2.0]",
    "tests/test_contact.py::test_jacobian_equals_central_differences",
    "tests/test_contact.py::test_several_contacts_equal_single_elements",
    "tests/test_contact.py::test_solve_matches_time_integration",
    "tests/test_continuation.py::test_batch_equals_one_by_one",
    "tests/test_continuation.py::test_duffing_converges_in_harmonics",
    "tests/test_coulomb.py::test_stops_beta_051",
    "tests/test_coulomb_cli.py::test_stops_map_cli",
    "tests/test_cyclic.py::test_linear_sector_equals_block_circulant_solve",
    "tests/test_cyclic.py::test_travelling_wave_frf_equals_full_24_sector_hb",
    "tests/test_cyclic.py::test_travelling_wave_gradient_equals_full_disk_and_finite_differences",
    "tests/test_cyclic.py::test_travelling_wave_solve_equals_full_solve_small",
    "tests/test_engine.py::test_a_batch_warns_once_per_failing_lane_with_its_parameters",
    "tests/test_engine.py::test_a_branch_longer_than_one_chunk_equals_one_buffer_and_compiles_once",
    "tests/test_engine.py::test_absorber_neimark_sacker_points_and_folds_with_default_steps",
    "tests/test_engine.py::test_jenkins_damper_in_few_points_with_the_newmark_peak",
    "tests/test_engine.py::test_random_realistic_parameters_reach_their_bounds_with_defaults",
    "tests/test_entry_keywords.py::test_former_keywords_give_the_settings_objects_branch",
    "tests/test_errors_and_cli.py::test_cli_frf_json_and_files",
    "tests/test_errors_and_cli.py::test_impossible_continuation_returns_status_not_nans",
    "tests/test_fourier.py::test_custom_function_element_equals_builtin",
    "tests/test_fourier.py::test_max_abs_numpy_stack_equals_jax",
    "tests/test_friction_stability.py::test_saltation_is_the_default_and_its_multipliers_cross_one_at_the_folds",
    "tests/test_friction_stability.py::test_time_integration_leaves_the_unstable_orbit_and_stays_on_the_stable_ones",
    "tests/test_griffin.py::test_fig83_family_converges_everywhere_and_peaks_move",
    "tests/test_hill_parity.py::test_split_hill_equals_the_full_matrix_on_a_duffing_frf_with_odd_harmonics",
    "tests/test_hill_parity.py::test_split_hill_equals_the_full_matrix_on_a_localised_ring_orbit",
    "tests/test_isolas.py::test_hb_stable_states_by_time_integration_and_hill_at_three_harmonics",
    "tests/test_isolas.py::test_isola_closes_and_contains_time_integration_state",
    "tests/test_jenkins_monodromy.py::test_saltation_multipliers_match_the_newmark_period_map",
    "tests/test_jit.py::test_branch_program_with_options_equals_xla_defaults",
    "tests/test_linear_and_newton.py::test_implicit_gradient_matches_finite_differences",
    "tests/test_loop_native.py::test_element_hessian_unchanged",
    "tests/test_mistuning.py::test_hb_zero_mistuning_is_the_travelling_wave",
    "tests/test_mistuning.py::test_linear_mistuned_frf_and_peaks_equal_direct_solve",
    "tests/test_mistuning.py::test_mistuned_hb_stuck_dampers_equals_linear",
    "tests/test_mistuning.py::test_sampled_mistuning_is_the_first_sample",
    "tests/test_mistuning.py::test_whitehead_bound_and_zero_mistuning",
    "tests/test_modal_design.py::test_modal_damping_maximin_over_two_levels_equalises_the_damping",
    "tests/test_modal_design.py::test_root_derivatives_second_order_adjoint_equals_the_closed_form",
    "tests/test_modal_design.py::test_synthesised_peak_and_modal_damping_optima_equal_closed_forms",
    "tests/test_modes.py::test_batched_modes_and_points",
    "tests/test_modes.py::test_cli_mode_writes_backbone_and_plot",
    "tests/test_modes.py::test_conservative_multi_harmonic_mode_has_zero_damping",
    "tests/test_modes.py::test_duffing_one_harmonic_backbone_closed_form_and_zero_damping",
    "tests/test_modes.py::test_free_decay_from_the_mode_follows_its_frequency_and_damping",
    "tests/test_modes.py::test_gradients_of_frequency_and_damping_match_finite_differences",
    "tests/test_modes.py::test_linear_modes_equal_complex_eigenvalues_at_every_amplitude",
    "tests/test_modes.py::test_synthesised_peak_matches_full_frf_of_lightly_damped_griffin_damper",
    "tests/test_modes_arclength.py::test_bad_input_names_the_argument",
    "tests/test_modes_arclength.py::test_tanh_friction_mode_starts_on_the_stuck_mode",
    "tests/test_newmark.py::test_always_stuck_is_the_linear_oscillator_and_vmap",
    "tests/test_newmark.py::test_hb_matches_newmark_steady_state[0.0-0.0]",
    "tests/test_optimise.py::test_griffin_beta_optimum_matches_dense_sweep_with_fewer_frfs",
    "tests/test_optimise.py::test_griffin_slip_peak_gradient_matches_finite_differences",
    "tests/test_optimise.py::test_tmd_minimax_equals_nishihara_asami_closed_form",
    "tests/test_peak.py::test_duffing_peak_gradients_match_finite_differences",
    "tests/test_peak.py::test_duffing_peak_is_branch_maximum_next_to_fold",
    "tests/test_peak.py::test_duffing_peak_vmapped_over_designs",
    "tests/test_peak.py::test_linear_sdof_peak_closed_form",
    "tests/test_peak.py::test_peak_at_a_stick_slip_kink_is_the_branch_maximum",
    "tests/test_plot.py::test_family_is_coloured_by_its_parameter",
    "tests/test_reduce.py::test_reduced_model_solves_like_the_full_one",
    "tests/test_ring.py::test_single_oscillator_fold_hopf_and_stability",
    "tests/test_ring.py::test_single_oscillator_time_integration_vs_hb",
    "tests/test_ring.py::test_stability_at_harmonics_1_3_against_the_converged_orbit",
    "tests/test_ring.py::test_time_integration_states_are_stable_hb_points",
    "tests/test_shooting.py::test_jenkins_orbits_by_shooting_equal_the_exact_hb_element",
    "tests/test_shooting.py::test_nlvib_02_orbit_and_multipliers_equal_hb_and_hill[0.9]",
    "tests/test_smooth_elements.py::test_tanh_solve_matches_time_integration",
    "tests/test_snaking_catalogue.py::test_ci_catalogue_matches_the_stored_one",
    "tests/test_stability.py::test_autonomous_rayleigh_trivial_exponent_removed_and_liouville",
    "tests/test_stability.py::test_hill_agrees_with_monodromy_on_the_duffing_frf",
    "tests/test_start.py::test_nlvib_example_07_default_start",
    "tests/test_statuses.py::test_a_family_of_200_duffing_frfs_reaches_its_far_bound",
    "tests/test_sweep.py::test_duffing_peak_matches_the_closed_form_and_a_failed_set_has_its_status",
    "tests/test_truncation.py::test_auto_harmonics_frf_is_the_branch_at_the_chosen_h",
    "tests/test_truncation.py::test_auto_harmonics_griffin_damper",
    "tests/test_truncation.py::test_auto_harmonics_ring_localised_state",
    "tests/test_unilateral.py::test_aft_fallback_converges_to_exact",
    "tests/test_unilateral.py::test_exact_equals_sampled_march[harmonics0-0.3-1.0]",
    "tests/test_unilateral.py::test_exact_equals_sampled_march[harmonics1-0.0-1.0]",
    "tests/test_unilateral.py::test_exact_equals_sampled_march[harmonics2-50.0-1.0]",
    "tests/test_unilateral.py::test_exact_equals_sampled_march[harmonics5-0.2-1.0]",
    "tests/test_unilateral.py::test_exact_equals_sampled_march[harmonics6-0.1-0.9]",
    "tests/test_unilateral.py::test_jacobian_equals_central_differences",
    "tests/test_unilateral.py::test_several_contacts_equal_single_elements",
    "tests/test_unilateral.py::test_solve_matches_aft_solve",
    "tests/test_unilateral.py::test_solve_matches_time_integration",
}


def pytest_collection_modifyitems(config, items):
    matched = set()
    for item in items:
        for name in (item.nodeid, item.nodeid.split("[", 1)[0]):
            if name in SLOW:
                item.add_marker(pytest.mark.slow)
                matched.add(name)
    # a renamed or removed test would silently leave the list: say so when its file was collected and no longer
    # defines it (read from the file, so that running a few of its tests does not warn)
    files = {item.nodeid.split("::", 1)[0] for item in items}
    root = Path(str(config.rootpath))
    stale = sorted(n for n in SLOW - matched if n.split("::", 1)[0] in files
                   and f"def {n.split('::', 1)[1].split('[', 1)[0]}(" not in (root / n.split("::", 1)[0]).read_text())
    if stale:
        import warnings

        warnings.warn(f"tests/conftest.py SLOW names tests that do not exist: {stale}", pytest.PytestWarning,
                      stacklevel=1)
