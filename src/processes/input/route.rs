//! The inputs of an onshore route, declared once: `structure`, `load`, the route's
//! `discretisation` and `options`, and the sections' members ([`route_inputs!`]).

/// Declares the inputs of an onshore route: `structure`, `load`, its `discretisation` and
/// `options`, and the optional `sections`, `fatigue` and `extremes`.
macro_rules! route_inputs {
    ($(#[$meta:meta])* $name:ident { $(#[$load:meta])* discretisation: $disc:ty, options: $opts:ty }) => {
        #[derive(Debug, Clone, serde::Deserialize, utoipa::ToSchema)]
        #[serde(deny_unknown_fields)]
        $(#[$meta])*
        pub struct $name {
            pub structure: $crate::processes::input::structure::StructureInput,
            $(#[$load])*
            pub load: $crate::processes::input::load::LoadInput,
            #[serde(default)]
            pub discretisation: $disc,
            #[serde(default)]
            pub options: $opts,
            /// Section stresses at these heights (a tower; with `fatigue` or `extremes` alone,
            /// the default heights).
            pub sections: Option<$crate::processes::input::sections::SectionsInput>,
            pub fatigue: Option<$crate::processes::input::sections::FatigueInput>,
            pub extremes: Option<$crate::processes::input::sections::ExtremesInput>,
            /// `rotor` (on `analytic` so far, its default for the NREL 5-MW tower under wind) or
            /// `thesis` (the thesis' whole model; the other routes' default so far).
            pub aerodynamics: Option<$crate::processes::input::aerodynamics::AerodynamicsInput>,
        }

        impl $name {
            /// The structure, time step and load, resolved for `route`.
            pub fn basis(
                &self,
                route: &$crate::processes::input::load::LoadRoute,
                checks: &mut $crate::processes::input::validate::Checks,
            ) -> $crate::processes::input::load::Basis {
                $crate::processes::input::load::resolve_basis(
                    &self.structure,
                    &self.discretisation.structural(),
                    &self.load,
                    route,
                    checks,
                )
            }

            /// Whether the rotor runs (see [`resolve_aerodynamics`]) with the route's `support`.
            ///
            /// [`resolve_aerodynamics`]: $crate::processes::input::aerodynamics::resolve_aerodynamics
            pub fn rotor(
                &self,
                support: $crate::processes::input::aerodynamics::RotorSupport,
                checks: &mut $crate::processes::input::validate::Checks,
            ) -> $crate::processes::input::aerodynamics::AerodynamicsChoice {
                $crate::processes::input::aerodynamics::resolve_aerodynamics(
                    self.aerodynamics,
                    &self.structure,
                    self.discretisation.structural().stiffness,
                    &self.load,
                    self.sections.is_some() || self.fatigue.is_some() || self.extremes.is_some(),
                    support,
                    checks,
                )
            }

            /// The inputs of the sections' plan.
            pub fn plan(&self) -> $crate::processes::input::sections::PlanInputs<'_> {
                $crate::processes::input::sections::PlanInputs::new(
                    &self.structure,
                    self.sections.as_ref(),
                    self.fatigue.as_ref(),
                    self.extremes.as_ref(),
                )
            }
        }
    };
}
pub(crate) use route_inputs;
