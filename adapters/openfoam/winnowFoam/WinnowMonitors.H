/*
 * WinnowMonitors: one CSV row per time step of what a user of a coupled run
 * watches (postProcessing/winnow/<startTime>/monitors.csv, master rank):
 * the DEM summary (particle count, mass, kinetic energy, mean velocity,
 * sub-steps, the server's wall time), the solid volume and the bed height
 * from the void fraction, the area-averaged pressure on chosen patches and
 * the pressure drop between the first two, raw and less the gas head.
 * Definitions match the built-in solver's monitors (src/drivers/fluid_monitors):
 * the bed height is where the cumulative solid volume, counted up against
 * gravity, reaches 95 % (each cell's solid spread evenly over its height).
 */
#ifndef winnowMonitors_H
#define winnowMonitors_H

#include "fvMesh.H"
#include "volFields.H"
#include "surfaceFields.H"
#include "volFields.H"
#include "OFstream.H"
#include "FixedList.H"
#include "autoPtr.H"

namespace Foam
{

class WinnowMonitors
{
public:
    WinnowMonitors
    (
        const fvMesh& mesh,
        const dictionary& settings,
        const vector& gravity,
        scalar gasDensity
    );

    //- Appends the row for the current time. p is kinematic (p / rho).
    void write
    (
        const volScalarField& p,
        const volScalarField& voidFraction,
        const FixedList<scalar, 8>& dem,
        scalar demTime
    );

private:
    const fvMesh& mesh_;
    scalar rho_;
    vector up_;                 // unit vector against gravity (z if none)
    scalar gravity_;            // |g|
    labelList patches_;         // pressure patches
    vectorField patchCentres_;  // their area-weighted centres
    scalarField cellBottom_, cellTop_;  // each cell's extent along up_
    scalar bottom_, top_;       // the mesh's extent along up_
    label bins_;
    autoPtr<OFstream> file_;

    scalar patchPressure(const volScalarField& p, label patch) const;
    scalar bedHeight(const volScalarField& voidFraction, scalar& solid) const;
};

} // namespace Foam

#endif
