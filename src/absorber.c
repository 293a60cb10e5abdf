#include "dva/absorber.h"

#include <math.h>
#include <string.h>

double dva_absorber_tip_mass(const dva_absorber *abs, const dva_material *mats)
{
    if (abs->tip_material < 0)
        return abs->tip_mass;
    return mats[abs->tip_material].density * abs->tip_length * abs->tip_width
         * abs->tip_height;
}

void dva_absorber_pendulum(const dva_absorber *abs, const dva_material *mats,
                           dva_pendulum *out)
{
    out->segment = abs->segment;
    out->position = abs->position;
    if (abs->form == DVA_ABSORBER_PENDULUM) {
        out->mass = abs->mass;
        out->arm = abs->arm;
        out->stiffness = abs->stiffness;
        out->inertia = abs->inertia;
    } else {
        const dva_material *bm = &mats[abs->beam_material];
        double t = abs->beam_thickness, a = abs->mass_position;
        double Ib = abs->beam_width * t * t * t / 12.0, kx = 0.0;
        out->mass = dva_absorber_tip_mass(abs, mats);
        out->arm = a;
        out->inertia = 0.0;
        /* validated by the parser, so the model cannot refuse */
        abs->stiffness_model->fn(bm->E, Ib, abs->beam_length, a, &kx);
        out->stiffness = kx * a * a; /* eq. (37): k_a = k_x a^2 */
    }
    out->damping = abs->use_beta ? abs->beta * out->stiffness : abs->damping;
}

double dva_pendulum_frequency_hz(const dva_pendulum *p)
{
    return sqrt(p->stiffness / (p->mass * p->arm * p->arm)) / (2 * M_PI);
}
