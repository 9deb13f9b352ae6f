/*
 * plant_sumo_gui.c - the SUMO plant under sumo-gui: whether the SUMO at
 * the other end shows a view, its framing, the screenshots, and the CAVs'
 * colours (docs/SUMO.md), set only for someone watching.
 */
#include "plant/plant_sumo.h"
#include "plant/plant_sumo_impl.h"

#include <stdio.h>

/* sumo-gui: find out whether the SUMO at the other end shows a view; if
 * so, frame the second half of the segment and the gate, where the waves
 * meet the actuators.  Frames need a view. */
int psumo_gui_prepare(struct plant_sumo *ps, struct diag *d)
{
    struct sumo_session *s = ps->s;
    int yes = 0;
    if (s->opt.backend == SUMO_BACKEND_TRACI && s->ops->gui_is_running(s->h, &yes) != SHIM_OK)
        return psumo_fail(ps, d, "asking for sumo-gui's view");
    s->gui = yes != 0;
    if (ps->shots_dir[0] && !s->gui)
        return diag_set(d, CAV_EINVAL, NULL, 0, "screenshots",
                        "the SUMO at the other end shows no view (screenshots need sumo-gui)");
    double l_m = ps->p->road_km * 1000.0;
    if (s->gui && !s->opt.connect_host[0] &&
        s->ops->gui_set_boundary(s->h, 0.5 * l_m, -60.0, l_m + 150.0, 50.0) != SHIM_OK)
        return psumo_fail(ps, d, "framing the view");
    ps->next_shot_s = 0.0;
    return CAV_OK;
}

/* Ask sumo-gui for the frames due at plant time t (taken after SUMO's next step). */
int psumo_gui_frames(struct plant_sumo *ps, double t, struct diag *d)
{
    struct sumo_session *s = ps->s;
    if (!ps->shots_dir[0] || t < ps->next_shot_s - 1e-9)
        return CAV_OK;
    char file[SUMO_PATH_MAX + 32];
    snprintf(file, sizeof file, "%s/frame_%05.0f.png", ps->shots_dir, t);
    if (s->ops->gui_screenshot(s->h, file, SUMO_GUI_WIDTH, SUMO_GUI_HEIGHT) != SHIM_OK)
        return psumo_fail(ps, d, "taking a screenshot");
    while (ps->next_shot_s <= t + 1e-9)
        ps->next_shot_s += s->opt.shots_every_s;
    return CAV_OK;
}

/* Colours (docs/SUMO.md): the type's own colour (code COL_TYPE, -1) unless
 * sensing (a brighter one) or controlled (magenta). */
static const int colour_rgb[][3] = {
    {255, 230, 0}, /* a triggered (sensing) inactive CAV: yellow */
    {0, 255, 0},   /* a sensing probe: bright green              */
    {255, 140, 0}, /* a sensing actuator: orange                 */
    {255, 0, 255}, /* a controlled actuator: magenta             */
};
static const int type_rgb[][3] = {{0, 0, 0}, {0, 160, 0}, {200, 0, 0}};

int psumo_gui_colour(struct plant_sumo *ps, int id, const char *vid, bool controlled, bool sensing,
                     struct diag *d)
{
    struct sumo_session *s = ps->s;
    enum cav_type t = ps->dr->cav[id].type;
    int col = controlled ? COL_CONTROLLED
              : sensing  ? (t == CAV_ACTUATOR ? COL_SENSE_ACTUATOR
                            : t == CAV_PROBE  ? COL_SENSE_PROBE
                                              : COL_SENSE_INACTIVE)
                         : COL_TYPE;
    /* colours only for someone watching (sumo-gui): headless, each
     * would be a round trip under traci for nothing */
    bool watched = s->opt.gui || s->opt.connect_host[0];
    if (watched && col != ps->cav_color[id]) {
        const int *rgb = col == COL_TYPE ? type_rgb[t] : colour_rgb[col];
        if (s->ops->set_color(s->h, vid, rgb[0], rgb[1], rgb[2], 255) != SHIM_OK)
            return psumo_fail(ps, d, "colouring a CAV");
        ps->cav_color[id] = col;
    }
    return CAV_OK;
}
