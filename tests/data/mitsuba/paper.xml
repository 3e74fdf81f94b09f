<?xml version="1.0" encoding="utf-8"?>
<!-- Written for strata's tests in the format of the layeredbsdf plugin
     (Mitsuba 0.6 `multilayered`): every parameter the plugin reads appears
     at least once. Values are arbitrary but distinct, so a parameter landing
     in the wrong strata key shows. -->
<scene version="0.6.0">
    <integrator type="path_layered"/>

    <!-- Coated gold: the estimator settings, a chromatic medium, a conductor
         whose eta/k are relative to extEta. -->
    <bsdf type="multilayered" id="gold_coat">
        <boolean name="bidir" value="false"/>
        <string name="pdf" value="TRT"/>
        <integer name="maxDepth" value="100"/>
        <boolean name="MIS" value="true"/>
        <boolean name="multilayer" value="true"/>
        <integer name="stochPdfDepth" value="3"/>
        <integer name="pdfRepetitive" value="2"/>
        <float name="diffusePdf" value="0.1"/>
        <boolean name="bidirUseAnalog" value="false"/>
        <float name="maxSurvivalProb" value="0.9"/>
        <boolean name="ensureEnergyConservation" value="true"/>
        <integer name="nbLayers" value="2"/>

        <bsdf type="roughdielectric" name="surface_0">
            <string name="distribution" value="ggx"/>
            <float name="alpha" value="0.05"/>
            <float name="intIOR" value="1.5"/>
            <float name="extIOR" value="1.0"/>
            <boolean name="sampleVisible" value="true"/>
        </bsdf>
        <vector name="normal_0" x="0" y="0" z="1"/>
        <boolean name="aniso_0" value="false"/>
        <rgb name="sigmaT_0" value="0.5, 1, 2"/>
        <spectrum name="albedo_0" value="0.9"/>
        <float name="density_0" value="3"/>
        <vector name="orientation_0" x="0" y="1" z="0"/>
        <phase type="hg" name="phase_0">
            <float name="g" value="0.3"/>
        </phase>
        <bsdf type="roughconductor" name="surface_1">
            <string name="distribution" value="beckmann"/>
            <float name="alphaU" value="0.2"/>
            <float name="alphaV" value="0.4"/>
            <spectrum name="eta" value="0.2, 0.9, 1.1"/>
            <spectrum name="k" value="3.9, 2.4, 2.1"/>
            <float name="extEta" value="1.25"/>
        </bsdf>
        <vector name="normal_1" x="0" y="0" z="1"/>
    </bsdf>

    <!-- A BSDF without id, three layers, named indices, defaults. -->
    <shape type="sphere">
        <bsdf type="twosided">
            <bsdf type="multilayered">
                <integer name="nbLayers" value="3"/>
                <bsdf type="dielectric" name="surface_0">
                    <string name="intIOR" value="water"/>
                    <string name="extIOR" value="vacuum"/>
                </bsdf>
                <spectrum name="sigmaT_0" value="2"/>
                <rgb name="albedo_0" value="0.5 0.6 0.7"/>
                <phase type="isotropic" name="phase_0"/>
                <bsdf type="roughdielectric" name="surface_1">
                    <float name="alphaU" value="0.1"/>
                    <float name="alphaV" value="0.3"/>
                    <float name="intIOR" value="1.6"/>
                    <float name="extIOR" value="1.333"/>
                </bsdf>
                <phase type="hg" name="phase_1"/>
                <bsdf type="diffuse" name="surface_2">
                    <srgb name="reflectance" value="#804020"/>
                </bsdf>
            </bsdf>
        </bsdf>
    </shape>

    <!-- Transmissive: a sheet between two exteriors, and Mitsuba's defaults. -->
    <bsdf type="multilayered" id="sheet">
        <bsdf type="roughdielectric" name="surface_0"/>
        <spectrum name="sigmaT_0" value="0.25"/>
        <spectrum name="albedo_0" value="0.5"/>
        <phase type="hg" name="phase_0"><float name="g" value="-0.2"/></phase>
        <bsdf type="roughdielectric" name="surface_1">
            <float name="alpha" value="0"/>
            <float name="intIOR" value="1.0"/>
            <float name="extIOR" value="1.5046"/>
        </bsdf>
    </bsdf>

    <!-- A null (index-matched) top over a perfect mirror. -->
    <bsdf type="multilayered" id="mirror">
        <integer name="nbLayers" value="2"/>
        <bsdf type="null" name="surface_0"/>
        <phase type="isotropic" name="phase_0"/>
        <bsdf type="conductor" name="surface_1">
            <string name="material" value="none"/>
        </bsdf>
    </bsdf>

    <bsdf type="diffuse" id="plain"/>
</scene>
